use clap::Parser;

fn main() -> std::process::ExitCode {
    // Writing into a closed pipe (`tangent inspect X | head`) ends quietly, as CLI tools do.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // A panic inside the guard around third-party parsers becomes the error it returns, not a
    // second message; a write interrupted by Ctrl-C leaves no temporary file.
    tangent_core::io::guard::install_quiet_hook();
    #[cfg(unix)]
    tangent_core::io::cleanup::install_signal_handlers();
    let cli = tangent::cli::Cli::parse();
    match tangent::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
