faac_macros::include_fz!("../tests/fixtures/ui/does_not_exist.fz");

fn main() {}
