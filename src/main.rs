//! The `foamfit` command line: a thin layer over the library (see `src/cli/`).

mod cli;

fn main() {
    if let Err(e) = cli::run() {
        // One line: the reason, with its causes.
        let mut msg = format!("error: {e}");
        for cause in e.chain().skip(1) {
            // Errors that show their source in their own text (`path: {source}`) would
            // repeat the OS error: add a cause only when it says something new.
            let cause = cause.to_string();
            if !msg.contains(&cause) {
                msg.push_str(&format!(": {cause}"));
            }
        }
        eprintln!("{}", foamfit::numerics::limits::cut_long_words(&msg));
        std::process::exit(1);
    }
}
