//! The `foamfit` command line: a thin layer over the library (see `src/cli/`).

mod cli;

fn main() {
    if let Err(e) = cli::run() {
        // One line: the reason, with its causes.
        let mut msg = format!("error: {e}");
        for cause in e.chain().skip(1) {
            msg.push_str(&format!(": {cause}"));
        }
        eprintln!("{msg}");
        std::process::exit(1);
    }
}
