use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = tangent::cli::Cli::parse();
    match tangent::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
