//! The Rust back end: the one generator. A checked [`Program`] in, the tokens of one module out
//! ([`generate`], for `include_fz!` and `faac emit`); a single [`System`] in, the tokens of its
//! engine module out ([`generate_system`], for `faac eval --engine compiled`).
//!
//! Each map is compiled by the first kernel whose guard holds, tried in priority order
//! ([`select`], the guarded lowering rules of cranelift's ISLE):
//! 1. **lattice** ([`lattice`]): the closed-form FAAC map code, when the map fits it
//!    ([`crate::analysis::lattice::lattice`]: exact semantics, two clamped triangle inputs, one
//!    triangle output, min/min/max, a centroid);
//! 0. **general** ([`general`]): any system, fuzzylite's engine step by step as branch-free code.
//!
//! [`Kernels::General`] skips rule 1, so that tests can compare the two kernels on the same map.
//! The generated code uses only `core` float operations and constants, allocates nothing and
//! references nothing from this crate.

pub mod general;
pub mod lattice;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::analysis::lattice::Lattice;
use crate::analysis::names;
use crate::ir::schema;
use crate::ir::{self, Program, Sampling, Shape, System};

/// Which kernels [`select`] may choose from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernels {
    /// Every rule, in priority order (the lattice kernel where it applies).
    #[default]
    Auto,
    /// The general kernel only (for tests and benchmarks of the general kernel).
    General,
}

/// The kernel chosen for a map.
#[derive(Debug, Clone, PartialEq)]
pub enum Kernel<'s> {
    /// The lattice kernel, with the map's data.
    Lattice(Box<Lattice<'s>>),
    /// The general kernel.
    General,
}

/// The kernel of `system`: rule 1, the lattice kernel, if allowed and its guard holds; else
/// rule 0, the general kernel. The second value says why each rule above the chosen one did not
/// apply (`faac emit --explain` prints it).
pub fn select(system: &System, kernels: Kernels) -> (Kernel<'_>, Vec<String>) {
    let mut why_not = Vec::new();
    if kernels == Kernels::Auto {
        match crate::analysis::lattice::lattice(system) {
            Ok(l) => return (Kernel::Lattice(Box::new(l)), why_not),
            Err(why) => why_not.push(format!("lattice kernel: {why}")),
        }
    } else {
        why_not.push("lattice kernel: the general kernel was asked for".to_string());
    }
    (Kernel::General, why_not)
}

/// What [`generate`] needs besides the program.
#[derive(Debug, Clone, PartialEq)]
pub struct CodegenOptions {
    /// Name of the generated module (`faac` for `rules/faac.fz`).
    pub module_name: String,
    /// The source path as written by the user, emitted as `SOURCE`.
    pub source_path: String,
    /// Absolute path of the source file; when set, the module contains
    /// `const _: &str = include_str!(PATH);` so that editing the file rebuilds the crate.
    pub include_path: Option<String>,
    /// Replaces the sampling of every integral defuzzifier when set.
    pub sampling: Option<Sampling>,
    /// Use the SSE2 `minsd`/`maxsd` intrinsics on x86-64 (one `unsafe` block in the generated
    /// module, under `#[allow(unsafe_code)]`). `false` emits `f64::min`/`max` only, for crates
    /// that `#![forbid(unsafe_code)]`; the maps are then slower but still branch-free.
    pub intrinsics: bool,
    /// The kernels to choose from.
    pub kernels: Kernels,
}

/// The tokens of the whole module for `program`: one function `NAME(a, b) -> f64` per map with
/// two inputs and one output (the lattice kernel's, or a call of the map's general module), one
/// module per map compiled by the general kernel, `VARIABLES`, `MAPS`, `params`, `Variant`,
/// `VARIANTS`, `variant(name)` and `variants`.
pub fn generate(program: &Program, opts: &CodegenOptions) -> TokenStream {
    let header = header(&opts.module_name, &opts.source_path, opts.include_path.as_deref(), &program.scale);
    let variables = program.variables.iter().map(variable_entry);
    let systems: Vec<System> = program.maps.iter().map(|m| with_sampling(m, opts.sampling)).collect();
    let mut maps_meta = Vec::new();
    let mut items = Vec::new();
    let mut any_lattice = false;
    for system in &systems {
        let (kernel, _) = select(system, opts.kernels);
        any_lattice |= matches!(kernel, Kernel::Lattice(_));
        let name = format_ident!("{}", names::ident(&system.name));
        let pair = system.inputs.len() == 2 && system.outputs.len() == 1;
        match &kernel {
            Kernel::Lattice(l) => items.push(lattice::map_fn(l, l.sampling)),
            Kernel::General => {
                items.push(general::module(system, &names::ident(&system.name)));
                if pair {
                    let doc = format!(
                        "Map `{}` (general kernel); branch-free but for the constructs docs/codegen.md names.",
                        Program::signature(system)
                    );
                    let [a, b] = lattice::arg_idents(&system.inputs[0].name, &system.inputs[1].name);
                    items.push(quote! {
                        #[doc = #doc]
                        pub fn #name(#a: f64, #b: f64) -> f64 {
                            #name::evaluate([#a, #b])[0]
                        }
                    });
                }
            }
        }
        if pair {
            maps_meta.push(map_entry(system, &kernel));
        }
    }
    let params = params_module(program);
    let variants = variants_items(program);
    let module = format_ident!("{}", opts.module_name);
    // The trait only when a map uses it (a module of general-kernel maps would warn of dead code).
    let lattice = if any_lattice { lattice_trait(opts.intrinsics) } else { TokenStream::new() };
    quote! {
        #[doc = "Fuzzy maps, parameters and controller variants compiled from the `.fz` file."]
        #[allow(clippy::all, reason = "generated code")]
        pub mod #module {
            #header
            /// Every variable (inputs and outputs), in declaration order.
            pub const VARIABLES: &[Variable] = &[#(#variables),*];
            /// Every map with two inputs and one output, in declaration order.
            pub const MAPS: &[Map] = &[#(#maps_meta),*];
            #lattice
            #(#items)*
            #params
            #variants
        }
    }
}

/// `system` with every integral defuzzifier's sampling replaced by `sampling`, if given.
fn with_sampling(system: &System, sampling: Option<Sampling>) -> System {
    let mut s = system.clone();
    if let Some(sampling) = sampling {
        s.set_sampling(sampling);
    }
    s
}

/// What [`generate_system`] needs besides the system.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SystemCodegenOptions {
    /// Name of the generated module; `None`: the system's name made an identifier by
    /// [`names::ident`].
    pub module_name: Option<String>,
    /// The kernels to choose from.
    pub kernels: Kernels,
}

/// The module's identifier for `system` under `opts`.
pub fn system_module_name(system: &System, opts: &SystemCodegenOptions) -> String {
    opts.module_name.clone().unwrap_or_else(|| names::ident(&system.name))
}

/// The tokens of the engine module of `system`: `NAME`, `INPUTS`, `OUTPUTS`, `pub struct
/// Engine` (`new`, `restart`, `process`, `values`) and `pub fn evaluate(inputs) -> outputs` on a
/// fresh engine, from the kernel [`select`] chooses.
pub fn generate_system(system: &System, opts: &SystemCodegenOptions) -> TokenStream {
    let module = system_module_name(system, opts);
    // The lattice kernel's function gets a fixed name here: the system's own name is data
    // (`NAME`), so that it can collide with no item of the module (`evaluate`, `INPUTS`, …).
    let kernel = System { name: LATTICE_FN.to_string(), ..system.clone() };
    match select(&kernel, opts.kernels).0 {
        Kernel::Lattice(l) => {
            let f = lattice::map_fn(&l, l.sampling);
            let name = format_ident!("{}", LATTICE_FN);
            let body = quote! {
                let v = #name(inputs[0], inputs[1]);
                self.previous[0] = self.value[0];
                self.value[0] = v;
            };
            let trait_ = lattice_trait(true);
            shell(system, &module, quote!(#trait_ #f), body)
        }
        Kernel::General => general::module(system, &module),
    }
}

/// The name of the lattice kernel's function in an engine module ([`generate_system`]).
const LATTICE_FN: &str = "lattice_map";

/// The engine module of a system around the kernel's `items` and `process` statements (which
/// set `self.value` and `self.previous`).
pub(crate) fn shell(system: &System, module: &str, items: TokenStream, process: TokenStream) -> TokenStream {
    let module = format_ident!("{}", module);
    let n = system.inputs.len();
    let m = system.outputs.len();
    let name = &system.name;
    let var_entry = |name: &str, lo: f64, hi: f64| {
        let (lo, hi) = (lit(lo), lit(hi));
        quote!(Variable { name: #name, lo: #lo, hi: #hi })
    };
    let inputs = system.inputs.iter().map(|v| var_entry(&v.name, v.lo, v.hi));
    let outputs = system.outputs.iter().map(|v| var_entry(&v.name, v.lo, v.hi));
    let doc = format!("The fuzzy system `{name}`, compiled by `faac_dsl::back::rust`.");
    quote! {
        #[doc = #doc]
        #[allow(
            clippy::all,
            dead_code,
            unused,
            non_snake_case,
            non_upper_case_globals,
            reason = "generated code"
        )]
        pub mod #module {
            /// The system's name.
            pub const NAME: &str = #name;
            /// A variable: name and range.
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct Variable {
                /// Name as declared.
                pub name: &'static str,
                /// Lower end of the range.
                pub lo: f64,
                /// Upper end of the range.
                pub hi: f64,
            }
            /// The inputs, in declaration order (the order of `process`'s argument).
            pub const INPUTS: [Variable; #n] = [#(#inputs),*];
            /// The outputs, in declaration order (the order of `process`'s result).
            pub const OUTPUTS: [Variable; #m] = [#(#outputs),*];
            #items
            /// The engine's state: every output's crisp value and its last finite value.
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct Engine {
                value: [f64; #m],
                previous: [f64; #m],
            }
            impl Default for Engine {
                fn default() -> Self {
                    Self::new()
                }
            }
            impl Engine {
                /// A restarted engine: every value NaN.
                pub const fn new() -> Self {
                    Self { value: [f64::NAN; #m], previous: [f64::NAN; #m] }
                }
                /// fuzzylite's `restart()`: forget every value.
                pub fn restart(&mut self) {
                    *self = Self::new();
                }
                /// The outputs' current crisp values.
                pub fn values(&self) -> [f64; #m] {
                    self.value
                }
                /// One evaluation: inputs in, the outputs' new crisp values out.
                pub fn process(&mut self, inputs: [f64; #n]) -> [f64; #m] {
                    #process
                    self.value
                }
            }
            /// One evaluation on a fresh [`Engine`] (no state carried between calls).
            pub fn evaluate(inputs: [f64; #n]) -> [f64; #m] {
                Engine::new().process(inputs)
            }
        }
    }
}

/// A module with the same items as [`generate`]'s but no content: every named map returns NaN and
/// every table is empty. `faac-macros` emits it next to a `compile_error!` so that the user sees
/// one error instead of a cascade. `maps` lists `(name, [input0, input1])` as far as they are known.
pub fn stub(opts: &CodegenOptions, maps: &[(String, [String; 2])]) -> TokenStream {
    let header = header(&opts.module_name, &opts.source_path, opts.include_path.as_deref(), &[]);
    // The parameters get fixed names: the scanned ones may repeat or clash in a broken file, and
    // a caller only relies on the function's name and arity.
    let fns = maps.iter().map(|(name, _)| {
        let name = format_ident!("{}", names::ident(name));
        quote! {
            /// Stub: the `.fz` file did not compile.
            pub fn #name(x0: f64, x1: f64) -> f64 {
                let _ = (x0, x1);
                f64::NAN
            }
        }
    });
    let module = format_ident!("{}", opts.module_name);
    let variants = variants_items_with(&[], &[]);
    quote! {
        #[doc = "Stub: the `.fz` file did not compile (see the error above)."]
        #[allow(dead_code, clippy::all, reason = "stub emitted next to a compile error")]
        pub mod #module {
            #header
            /// Empty: the file did not compile.
            pub const VARIABLES: &[Variable] = &[];
            /// Empty: the file did not compile.
            pub const MAPS: &[Map] = &[];
            #(#fns)*
            /// Empty: the file did not compile.
            pub mod params {}
            #variants
        }
    }
}

/// `SOURCE`, `SCALE`, the rebuild trigger and the `Variable` / `Map` types.
fn header(module: &str, source: &str, include: Option<&str>, scale: &[String]) -> TokenStream {
    let include = include.map(|p| quote! { const _: &str = include_str!(#p); });
    let doc = format!("Compiled from `{source}` (module `{module}`).");
    quote! {
        #![doc = #doc]
        #include
        /// The source file as written in the `include_fz!` invocation.
        pub const SOURCE: &str = #source;
        /// The linguistic scale, in declaration order.
        pub const SCALE: &[&str] = &[#(#scale),*];

        /// A declared variable: universe `[lo, hi]` (SI), unit as written, and its terms'
        /// triangles `(a, b, c)` (empty unless every term is a triangle).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Variable {
            /// Name as written.
            pub name: &'static str,
            /// Lower end of the universe.
            pub lo: f64,
            /// Upper end of the universe.
            pub hi: f64,
            /// Unit as written (empty if dimensionless).
            pub unit: &'static str,
            /// Triangles `(a, b, c)`, one per term, when every term is a triangle; else empty.
            pub terms: &'static [(f64, f64, f64)],
        }

        /// A compiled map and its metadata.
        #[derive(Debug, Clone, Copy)]
        pub struct Map {
            /// Name as written.
            pub name: &'static str,
            /// Input variable names in signature order.
            pub inputs: [&'static str; 2],
            /// Output variable name.
            pub output: &'static str,
            /// Consequent term index per rule cell, row-major in signature order (`None`: no
            /// rule), for a map compiled by the lattice kernel; empty for the others.
            pub rules: &'static [Option<usize>],
            /// The compiled, branch-free map function.
            pub eval: fn(f64, f64) -> f64,
        }
    }
}

/// The private `Lattice` trait of the generated module: `fmin` / `fmax` as one `minsd` / `maxsd`
/// each on x86-64 (unless `intrinsics` is off), where `f64::min` / `f64::max` must also handle
/// NaN operands and cost four to five instructions. The map functions never feed them a NaN they
/// care about: clamped inputs are finite, memberships and strengths are finite, and the NaN rule
/// is applied arithmetically at the end. A plain `if a < b { a } else { b }` (or
/// `select_unpredictable`) would be the same instruction in isolation, but after SLP
/// vectorisation LLVM turned some of them into conditional jumps; the intrinsics are opaque to
/// it.
fn lattice_trait(intrinsics: bool) -> TokenStream {
    let declaration = quote! {
        /// NaN-agnostic `min` / `max` for the map functions: one compare and one select each.
        trait Lattice {
            /// The smaller of `self` and `o` (`o` when they compare equal or one is NaN).
            fn fmin(self, o: f64) -> f64;
            /// The larger of `self` and `o` (`o` when they compare equal or one is NaN).
            fn fmax(self, o: f64) -> f64;
        }
    };
    let portable = quote! {
        impl Lattice for f64 {
            #[inline(always)]
            fn fmin(self, o: f64) -> f64 {
                f64::min(self, o)
            }
            #[inline(always)]
            fn fmax(self, o: f64) -> f64 {
                f64::max(self, o)
            }
        }
    };
    if !intrinsics {
        return quote!(#declaration #portable);
    }
    quote! {
        #declaration
        #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
        #[allow(unsafe_code, reason = "SSE2 scalar min/max intrinsics; SSE2 is enabled for this impl")]
        impl Lattice for f64 {
            #[inline(always)]
            fn fmin(self, o: f64) -> f64 {
                use ::core::arch::x86_64::{_mm_cvtsd_f64, _mm_min_sd, _mm_set_sd};
                // SAFETY: the impl exists only when SSE2 is enabled (always, on x86-64).
                unsafe { _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(self), _mm_set_sd(o))) }
            }
            #[inline(always)]
            fn fmax(self, o: f64) -> f64 {
                use ::core::arch::x86_64::{_mm_cvtsd_f64, _mm_max_sd, _mm_set_sd};
                // SAFETY: as for `fmin`.
                unsafe { _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(self), _mm_set_sd(o))) }
            }
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
        #portable
    }
}

/// A float literal (a negative value is `-` and a literal, valid wherever an operand is; never
/// the receiver of a method call), non-finite values use the `f64` constants.
fn lit(v: f64) -> TokenStream {
    if v.is_nan() {
        quote!(f64::NAN)
    } else if v == f64::INFINITY {
        quote!(f64::INFINITY)
    } else if v == f64::NEG_INFINITY {
        quote!(f64::NEG_INFINITY)
    } else if v.is_sign_negative() {
        let l = Literal::f64_suffixed(-v);
        quote!(-#l)
    } else {
        let l = Literal::f64_suffixed(v);
        quote!(#l)
    }
}

fn variable_entry(v: &ir::Variable) -> TokenStream {
    let name = &v.name;
    let (lo, hi) = (lit(v.lo), lit(v.hi));
    let unit = v.unit.clone().unwrap_or_default();
    let triangles: Option<Vec<TokenStream>> = v
        .terms
        .iter()
        .map(|t| match t.shape {
            Shape::Triangle { a, b, c } => {
                let (a, b, c) = (lit(a), lit(b), lit(c));
                Some(quote!((#a, #b, #c)))
            }
            _ => None,
        })
        .collect();
    let terms = triangles.unwrap_or_default();
    quote! { Variable { name: #name, lo: #lo, hi: #hi, unit: #unit, terms: &[#(#terms),*] } }
}

fn map_entry(m: &System, kernel: &Kernel<'_>) -> TokenStream {
    let name = &m.name;
    let f = format_ident!("{}", names::ident(&m.name));
    let (i0, i1, out) = (&m.inputs[0].name, &m.inputs[1].name, &m.outputs[0].name);
    let cells: &[Option<usize>] = match kernel {
        Kernel::Lattice(l) => &l.cells,
        Kernel::General => &[],
    };
    let rules = cells.iter().map(|r| match r {
        Some(k) => quote!(Some(#k)),
        None => quote!(None),
    });
    quote! { Map { name: #name, inputs: [#i0, #i1], output: #out, rules: &[#(#rules),*], eval: #f } }
}

/// `pub mod params`: one module per parameter block, one constant per entry (scalars `f64`,
/// ranges `(f64, f64)`, sample counts `usize`).
fn params_module(p: &Program) -> TokenStream {
    let blocks = p.param_blocks.iter().map(|block| {
        let name = format_ident!("{}", names::ident(&block.name));
        let entries = block.entries.iter().map(|e| {
            let c = format_ident!("{}", e.name.to_uppercase());
            let samples = schema::param(&e.name).is_some_and(|s| s.dim.samples);
            let doc = format!("`{}` (SI).", e.name);
            match e.value {
                ir::ParamValue::Scalar(v) if samples => {
                    let n = v.max(0.0).round() as usize;
                    quote!(#[doc = #doc] pub const #c: usize = #n;)
                }
                ir::ParamValue::Scalar(v) => {
                    let v = lit(v);
                    quote!(#[doc = #doc] pub const #c: f64 = #v;)
                }
                ir::ParamValue::Range(a, b) => {
                    let (a, b) = (lit(a), lit(b));
                    quote!(#[doc = #doc] pub const #c: (f64, f64) = (#a, #b);)
                }
            }
        });
        let doc = format!("Parameter block `{}`.", block.name);
        quote!(#[doc = #doc] pub mod #name { #(#entries)* })
    });
    quote! {
        /// Every parameter block as written, values in SI.
        pub mod params { #(#blocks)* }
    }
}

fn variants_items(p: &Program) -> TokenStream {
    let names: Vec<&str> = p.maps.iter().map(|m| m.name.as_str()).collect();
    variants_items_with(&p.variants, &names)
}

/// `Variant`, `VARIANTS`, `variant(name)` and `variants`.
fn variants_items_with(variants: &[ir::Variant], map_names: &[&str]) -> TokenStream {
    let slot = |id: Option<ir::MapId>| match id.and_then(|i| map_names.get(i)) {
        Some(name) => {
            let f = format_ident!("{}", names::ident(name));
            quote!(Some(super::#f))
        }
        None => quote!(None),
    };
    let pairs = |list: &[(String, f64)]| {
        let items = list.iter().map(|(n, v)| {
            let v = lit(*v);
            quote!((#n, #v))
        });
        quote!(&[#(#items),*])
    };
    let consts = variants.iter().map(|v| {
        let c = format_ident!("{}", names::ident(&v.name).to_uppercase());
        let name = &v.name;
        let parent = match &v.parent {
            Some(p) => quote!(Some(#p)),
            None => quote!(None),
        };
        let (mafm, dmrfm, rqsfm) = (slot(v.mafm), slot(v.dmrfm), slot(v.rqsfm));
        let (tank, recovery, stiff, eps_measured) = (
            v.mechanisms.tank,
            v.mechanisms.recovery,
            v.mechanisms.stiffness_adaptation,
            v.mechanisms.eps_measured,
        );
        let (fixed, values) = (pairs(&v.fixed), pairs(&v.values));
        let doc = format!("Variant `{}`.", v.name);
        quote! {
            #[doc = #doc]
            pub const #c: super::Variant = super::Variant {
                name: #name, parent: #parent, mafm: #mafm, dmrfm: #dmrfm, rqsfm: #rqsfm,
                tank: #tank, recovery: #recovery, stiffness_adaptation: #stiff, eps_measured: #eps_measured,
                fixed: #fixed, values: #values,
            };
        }
    });
    let list = variants.iter().map(|v| {
        let c = format_ident!("{}", names::ident(&v.name).to_uppercase());
        quote!(variants::#c)
    });
    quote! {
        /// A fully resolved controller variant.
        #[derive(Debug, Clone, Copy)]
        pub struct Variant {
            /// Name as written.
            pub name: &'static str,
            /// The variant it derives from.
            pub parent: Option<&'static str>,
            /// Active mass-adaptation map.
            pub mafm: Option<fn(f64, f64) -> f64>,
            /// Active damper–mass-ratio map.
            pub dmrfm: Option<fn(f64, f64) -> f64>,
            /// Active lower-bound map.
            pub rqsfm: Option<fn(f64, f64) -> f64>,
            /// Energy tank on.
            pub tank: bool,
            /// Contact recovery on.
            pub recovery: bool,
            /// AAC stiffness adaptation on.
            pub stiffness_adaptation: bool,
            /// ε (Eq. 16) from the measured position.
            pub eps_measured: bool,
            /// Fixed values replacing adapted ones (SI).
            pub fixed: &'static [(&'static str, f64)],
            /// Every schema parameter, flattened, SI, schema order.
            pub values: &'static [(&'static str, f64)],
        }

        /// One constant per variant, named after it in upper case.
        pub mod variants { #(#consts)* }

        /// Every variant, in declaration order.
        pub const VARIANTS: &[Variant] = &[#(#list),*];

        /// The variant named `name`.
        pub fn variant(name: &str) -> Option<&'static Variant> {
            VARIANTS.iter().find(|v| v.name == name)
        }
    }
}
