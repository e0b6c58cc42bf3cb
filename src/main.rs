use clap::Parser;

fn main() -> std::process::ExitCode {
    // Writing into a closed pipe (`tangent inspect X | head`) ends quietly, as CLI tools do.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = tangent::cli::Cli::parse();
    match tangent::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
