//! proxygi's evaluation, as a library the command line and the tests call: the paper's
//! figures and report ([`figures`], `proxygi figures`), the benchmark ([`bench`],
//! `proxygi bench`) and the error against the Monte Carlo truth and the order-4 ideal on
//! random scenes ([`accuracy`], `proxygi accuracy`). Their one error metric is
//! [`figures::metrics`]; their one "render these settings and read the layers back" is
//! [`figures::frames`].

pub mod accuracy;
pub mod bench;
pub mod figures;
