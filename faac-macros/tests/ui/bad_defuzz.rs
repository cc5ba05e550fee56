faac_macros::include_fz!("../rules/faac.fz", defuzz = "samples:1");

fn main() {}
