//! The `mott` command-line tool.

fn main() {
    eprintln!("mott: the command line is being written (issues 3-5)");
    std::process::exit(2);
}
