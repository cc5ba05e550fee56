//! The `faac` command line.

fn main() {
    println!("faac: under construction");
}
