faac_macros::include_fz!("../tests/fixtures/ui/syntax_error.fz");

fn main() {
    // The stub keeps the names the rest of the crate uses: no second error here.
    let _ = syntax_error::m(0.0, 0.0);
}
