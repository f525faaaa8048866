//! Generator of the straight-line SH products in `product_gen.rs` (Rust, f32 and f64) and
//! `product_gen.wgsl` (WGSL, f32), from the sparse Gaunt tensor, as SHEXP suggests
//! (docs/method.md section 2).
//!
//! Scheme, for `c = a * b` of order `n` (`c_i = sum_jk Gamma_ijk a_j b_k`):
//! 1. For every unordered pair `j <= k` that some nonzero `Gamma_ijk` uses, form the symmetric
//!    pair product once: `p_jk = a_j b_k + a_k b_j` (`j < k`, 2 multiplies) or
//!    `p_jj = a_j b_j` (1 multiply). For a square `c = a * a` it is `p_jk = a_j a_k` (1
//!    multiply) and the factor 2 of `j < k` moves into the coefficient.
//! 2. Each output `c_i = sum_{j<=k} Gamma_ijk p_jk`, with the terms whose coefficients are
//!    equal in magnitude (relative 1e-12) summed first and multiplied once.
//!
//! The WGSL functions take and return `array<f32, N>` (`N = 9` or `16`, index `l*l + l + m`):
//! `sh_mul9`, `sh_square9`, `sh_mul16`, `sh_square16`. Regenerate both files with
//! `UPDATE_GENERATED=1 cargo test -p proxygi-core codegen`; the test fails when the checked-in
//! files differ from the generator's output.

use crate::gaunt::Gaunt;
use std::fmt::Write as _;

/// Relative tolerance under which two coefficients of one output row share a multiply.
const GROUP_TOLERANCE: f64 = 1e-12;

/// One output coefficient: groups of `(|coefficient|, [(pair index, sign)])`.
type Row = Vec<(f64, Vec<(usize, f64)>)>;

/// The straight-line evaluation plan of one product kernel.
struct Plan {
    order: usize,
    square: bool,
    /// Unordered index pairs `(j, k)`, `j <= k`, in lexicographic order.
    pairs: Vec<(usize, usize)>,
    rows: Vec<Row>,
}

impl Plan {
    fn new(gaunt: &Gaunt, square: bool) -> Self {
        let n = gaunt.len();
        let mut pair_of = vec![None; n * n];
        let mut pairs = Vec::new();
        let mut terms: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for &(i, j, k, g) in &gaunt.entries {
            let (i, j, k) = (i as usize, j as usize, k as usize);
            if j > k {
                continue;
            }
            let p = *pair_of[j * n + k].get_or_insert_with(|| {
                pairs.push((j, k));
                pairs.len() - 1
            });
            let coefficient = if square && j < k { 2.0 * g } else { g };
            terms[i].push((p, coefficient));
        }
        // Pairs were met in (i, j, k) order; renumber them lexicographically.
        let mut sorted: Vec<usize> = (0..pairs.len()).collect();
        sorted.sort_by_key(|&p| pairs[p]);
        let mut rank = vec![0; pairs.len()];
        for (r, &p) in sorted.iter().enumerate() {
            rank[p] = r;
        }
        let pairs: Vec<(usize, usize)> = sorted.iter().map(|&p| pairs[p]).collect();
        let rows = terms
            .into_iter()
            .map(|mut row| {
                for t in &mut row {
                    t.0 = rank[t.0];
                }
                row.sort_by_key(|t| t.0);
                let mut groups: Row = Vec::new();
                for (p, c) in row {
                    let sign = c.signum();
                    match groups.iter_mut().find(|g| (g.0 - c.abs()).abs() <= GROUP_TOLERANCE * g.0) {
                        Some(g) => g.1.push((p, sign)),
                        None => groups.push((c.abs(), vec![(p, sign)])),
                    }
                }
                groups
            })
            .collect();
        Self { order: gaunt.order, square, pairs, rows }
    }

    fn len(&self) -> usize {
        self.order * self.order
    }

    fn multiplies(&self) -> usize {
        let pair_cost: usize =
            self.pairs.iter().map(|&(j, k)| if self.square || j == k { 1 } else { 2 }).sum();
        pair_cost + self.rows.iter().map(Vec::len).sum::<usize>()
    }

    fn adds(&self) -> usize {
        let pair_adds = if self.square { 0 } else { self.pairs.iter().filter(|(j, k)| j < k).count() };
        let row_adds: usize = self
            .rows
            .iter()
            .map(|row| row.iter().map(|g| g.1.len() - 1).sum::<usize>() + row.len().saturating_sub(1))
            .sum();
        pair_adds + row_adds
    }

    fn name(&self) -> String {
        format!("{}{}", if self.square { "square" } else { "mul" }, self.len())
    }

    /// Straight-line statements: the pair products, then each `c_i`, in a syntax common to
    /// Rust and WGSL (`let x = ...;`), with `literal` formatting each constant.
    fn body(&self, literal: &dyn Fn(f64) -> String) -> String {
        let mut s = String::new();
        for &(j, k) in &self.pairs {
            let rhs = if self.square {
                format!("a[{j}] * a[{k}]")
            } else if j == k {
                format!("a[{j}] * b[{j}]")
            } else {
                format!("a[{j}] * b[{k}] + a[{k}] * b[{j}]")
            };
            let _ = writeln!(s, "    let p{j}_{k} = {rhs};");
        }
        for (i, row) in self.rows.iter().enumerate() {
            let mut expr = String::new();
            for (g, (coefficient, terms)) in row.iter().enumerate() {
                // The group's sign is its first term's; the others are relative to it.
                let lead = terms[0].1;
                let op = match (g == 0, lead < 0.0) {
                    (true, false) => "",
                    (true, true) => "-",
                    (false, false) => " + ",
                    (false, true) => " - ",
                };
                let mut sum = String::new();
                for (t, &(p, sign)) in terms.iter().enumerate() {
                    let (j, k) = self.pairs[p];
                    let rel = if t == 0 {
                        ""
                    } else if sign * lead > 0.0 {
                        " + "
                    } else {
                        " - "
                    };
                    let _ = write!(sum, "{rel}p{j}_{k}");
                }
                let factor = if terms.len() == 1 { sum } else { format!("({sum})") };
                let _ = write!(expr, "{op}{} * {factor}", literal(*coefficient));
            }
            if expr.is_empty() {
                expr = literal(0.0);
            }
            s.push_str(&wrap(&format!("    let c{i} = {expr};")));
            s.push('\n');
        }
        s
    }

    fn outputs(&self) -> String {
        (0..self.len()).map(|i| format!("c{i}")).collect::<Vec<_>>().join(", ")
    }
}

/// Breaks a long statement before its binary `+`/`-` operators, at most `LINE` columns per
/// line, continuation lines indented by 8.
fn wrap(statement: &str) -> String {
    const LINE: usize = 100;
    let mut pieces = Vec::new();
    let mut start = 0;
    let bytes = statement.as_bytes();
    for i in 1..bytes.len().saturating_sub(2) {
        if bytes[i] == b' ' && (bytes[i + 1] == b'+' || bytes[i + 1] == b'-') && bytes[i + 2] == b' ' {
            pieces.push(&statement[start..i]);
            start = i + 1;
        }
    }
    pieces.push(&statement[start..]);
    let mut out = String::new();
    let mut line_len = 0;
    for (k, piece) in pieces.iter().enumerate() {
        if k > 0 && line_len + 1 + piece.len() > LINE {
            out.push_str("\n        ");
            line_len = 8;
        } else if k > 0 {
            out.push(' ');
            line_len += 1;
        }
        out.push_str(piece);
        line_len += piece.len();
    }
    out
}

fn plans() -> Vec<Plan> {
    let mut plans = Vec::new();
    for order in [3, 4] {
        let gaunt = Gaunt::new(order);
        plans.push(Plan::new(&gaunt, false));
        plans.push(Plan::new(&gaunt, true));
    }
    plans
}

fn f32_literal(v: f64) -> String {
    format!("{:?}", v as f32)
}

fn f64_literal(v: f64) -> String {
    format!("{v:?}")
}

/// Operation counts of each generated kernel: `(name, multiplies, adds)`, e.g.
/// `("mul16", _, _)`.
#[must_use]
pub fn product_op_counts() -> Vec<(String, usize, usize)> {
    plans().iter().map(|p| (p.name(), p.multiplies(), p.adds())).collect()
}

fn header(comment: &str, counts: &[(String, usize, usize)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{comment} generated by proxygi_core::codegen, do not edit; regenerate with");
    let _ = writeln!(s, "{comment} `UPDATE_GENERATED=1 cargo test -p proxygi-core codegen`.");
    let _ = writeln!(s, "{comment}");
    let _ = writeln!(s, "{comment} Straight-line SH products c_i = sum_jk Gamma_ijk a_j b_k truncated to");
    let _ = writeln!(s, "{comment} the operands' order (docs/method.md section 2), index l*l + l + m.");
    let _ = writeln!(s, "{comment} Operation counts:");
    for (name, mul, add) in counts {
        let _ = writeln!(s, "{comment}   {name}: {mul} multiplies, {add} adds");
    }
    s
}

/// Rust source of `product_gen.rs`: `mul9, square9, mul16, square16` (f32) and their `_f64`
/// twins.
#[must_use]
pub fn generate_product_code() -> String {
    let plans = plans();
    let counts: Vec<_> = plans.iter().map(|p| (p.name(), p.multiplies(), p.adds())).collect();
    let mut s = header("//", &counts);
    s.push('\n');
    for (ty, suffix, literal) in
        [("f32", "", &f32_literal as &dyn Fn(f64) -> String), ("f64", "_f64", &f64_literal)]
    {
        for p in &plans {
            let n = p.len();
            let what = if p.square { "SH square `a * a`" } else { "SH product `a * b`" };
            let _ = writeln!(s, "/// {what} of order {} ({ty}), truncated to order {}.", p.order, p.order);
            let _ = writeln!(s, "#[must_use]");
            if p.square {
                let _ = writeln!(s, "pub fn {}{suffix}(a: &[{ty}; {n}]) -> [{ty}; {n}] {{", p.name());
            } else {
                let _ = writeln!(
                    s,
                    "pub fn {}{suffix}(a: &[{ty}; {n}], b: &[{ty}; {n}]) -> [{ty}; {n}] {{",
                    p.name()
                );
            }
            s.push_str(&p.body(literal));
            let _ = writeln!(s, "    [{}]", p.outputs());
            let _ = writeln!(s, "}}\n");
        }
    }
    s.pop();
    s
}

/// WGSL source of `product_gen.wgsl`: `sh_mul9, sh_square9, sh_mul16, sh_square16` on
/// `array<f32, N>`.
#[must_use]
pub fn generate_product_wgsl() -> String {
    let plans = plans();
    let counts: Vec<_> = plans.iter().map(|p| (p.name(), p.multiplies(), p.adds())).collect();
    let mut s = header("//", &counts);
    let _ = writeln!(s, "//");
    let _ = writeln!(s, "// Representation: array<f32, 9> (order 3) and array<f32, 16> (order 4).");
    s.push('\n');
    for p in &plans {
        let n = p.len();
        if p.square {
            let _ = writeln!(s, "fn sh_{}(a: array<f32, {n}>) -> array<f32, {n}> {{", p.name());
        } else {
            let _ = writeln!(
                s,
                "fn sh_{}(a: array<f32, {n}>, b: array<f32, {n}>) -> array<f32, {n}> {{",
                p.name()
            );
        }
        s.push_str(&p.body(&f32_literal));
        let _ = writeln!(s, "    return array<f32, {n}>({});", p.outputs());
        let _ = writeln!(s, "}}\n");
    }
    s.pop();
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Compares `generated` with the checked-in file, or rewrites it under UPDATE_GENERATED=1.
    fn check_generated(relative: &str, generated: &str) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
        if std::env::var_os("UPDATE_GENERATED").is_some() {
            std::fs::write(&path, generated).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
            return;
        }
        let on_disk =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
        assert!(
            on_disk == generated,
            "{} is stale: regenerate with `UPDATE_GENERATED=1 cargo test -p proxygi-core codegen`",
            path.display()
        );
    }

    #[test]
    fn codegen_rust_is_up_to_date() {
        check_generated("src/product_gen.rs", &generate_product_code());
    }

    #[test]
    fn codegen_wgsl_is_up_to_date_and_valid() {
        let wgsl = generate_product_wgsl();
        check_generated("src/product_gen.wgsl", &wgsl);
        let module =
            naga::front::wgsl::parse_str(&wgsl).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&wgsl)));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("invalid WGSL: {e:?}"));
        for name in ["sh_mul9", "sh_square9", "sh_mul16", "sh_square16"] {
            assert!(module.functions.iter().any(|(_, f)| f.name.as_deref() == Some(name)), "{name} missing");
        }
    }

    #[test]
    fn codegen_counts_are_consistent() {
        // A square never costs more than the product; the order-4 product is a few hundred
        // multiplies (SHEXP; docs/method.md section 2).
        let counts = product_op_counts();
        let get = |n: &str| counts.iter().find(|c| c.0 == n).map(|c| c.1).unwrap_or(0);
        assert!(get("square9") < get("mul9") && get("square16") < get("mul16"));
        assert!((100..1000).contains(&get("mul16")), "{counts:?}");
    }
}
