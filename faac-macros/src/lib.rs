//! `faac-macros`: the `include_fz!` proc-macro, a thin shim over `faac_dsl::codegen`.
