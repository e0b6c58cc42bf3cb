//! The command line: subcommands over the headless core.
