faac_macros::include_fz!("/etc/faac.fz");

fn main() {}
