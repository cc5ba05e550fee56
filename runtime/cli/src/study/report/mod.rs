//! The study's report stage: the report's sections ([`sections`], with [`demands`],
//! [`fairness`], [`mechanisms`], [`regime`] and [`sensitivity`]), its figures ([`figures`]) and every file
//! a run writes ([`files`]; the claims, fairness and sensitivity tables in [`evidence`]), from the experiments' `Results` and the `Analyses`. The document
//! model and its Markdown and HTML are `crate::report`; the figure types are `crate::plot`.

pub mod demands;
pub mod evidence;
pub mod fairness;
pub mod figures;
pub mod files;
pub mod mechanisms;
pub mod regime;
pub mod results;
pub mod sections;
pub mod sensitivity;
