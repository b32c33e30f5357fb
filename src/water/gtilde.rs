//! G̃: the log kernel integrated against the floating beam's modes over the
//! interface (paper eq. A.4, D3), the matrix that turns modal velocities
//! into the water's normal-velocity source. Two quadratures: the reference
//! one, and the same sums as matrix products for long meshes.

use crate::config::GtildeRule;
use crate::structure::beam_modes::BeamModes;
use crate::water::green::Kernel;
use crate::water::green::{element_integrals, log_weighted_points, Rule};
use crate::water::mesh::{Mesh, Point};
use faer::Mat;

/// G̃_im = ∫_S ln(r_i/R0) f_m(X) dl over the interface elements (m), for
/// every collocation point i and floating-beam mode m (D3).
pub fn gtilde(mesh: &Mesh, modes: &BeamModes, rule: GtildeRule, r0: f64) -> Mat<f64> {
    gtilde_with(mesh, modes, rule, &Kernel::deep(r0))
}

/// [`gtilde`] with any kernel: over a bed, G̃ gains the image term
/// ∫_S ln(r'_i/(2h)) f_m dl, the same quadrature seen from the
/// collocation point's image (smooth: the image is at least 2(h − d)
/// from the interface).
pub fn gtilde_with(mesh: &Mesh, modes: &BeamModes, rule: GtildeRule, kernel: &Kernel) -> Mat<f64> {
    gtilde_parts(mesh, modes, rule, kernel)
}

/// G̃'s rows: the direct term, and the image term of a bed.
fn gtilde_parts(mesh: &Mesh, modes: &BeamModes, rule: GtildeRule, kernel: &Kernel) -> Mat<f64> {
    use rayon::prelude::*;
    let n = mesh.len();
    let nm = modes.len();
    let gauss = Rule::gauss(16);
    let singular = Rule::gauss(24);
    let interface: Vec<_> = mesh.elements[mesh.interface.clone()].to_vec();
    // Per element: mode values at the centre and (f − f_c) at the Gauss
    // points of the whole element (reused by every far row).
    let centre: Vec<Vec<f64>> = interface
        .iter()
        .map(|e| (0..nm).map(|m| modes.value(m, e.centre[0])).collect())
        .collect();
    let table: Vec<Vec<f64>> = interface
        .iter()
        .zip(&centre)
        .map(|(e, fc)| {
            let h = 0.5 * e.length;
            let mut t = Vec::with_capacity(gauss.nodes.len() * nm);
            for &x in &gauss.nodes {
                let xq = e.at(h * x)[0];
                t.extend((0..nm).map(|m| modes.value(m, xq) - fc[m]));
            }
            t
        })
        .collect();
    let integral: Vec<Vec<f64>> = interface
        .iter()
        .map(|e| {
            (0..nm)
                .map(|m| modes.integral(m, e.start[0], e.end[0]))
                .collect()
        })
        .collect();
    // Adds ∫_S ln(r/ℓ) f_m dl seen from p (ln ℓ = `ln_r0`) to `row`.
    let add_row = |p: Point, ln_r0: f64, row: &mut [f64]| {
        for (j, e) in interface.iter().enumerate() {
            let (il, _) = element_integrals(p, e);
            for m in 0..nm {
                row[m] += centre[j][m] * il - ln_r0 * integral[j][m];
            }
            if rule == GtildeRule::Centre {
                // D3 "centre": f taken at the centre, ∫ f dX replaced to match.
                for m in 0..nm {
                    row[m] += ln_r0 * (integral[j][m] - centre[j][m] * e.length);
                }
                continue;
            }
            // ∫ ln r (f − f_c): the whole-element rule when p is at least
            // one element length away, else graded pieces.
            let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
            let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
            let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
            let h = 0.5 * e.length;
            let dist = (u.clamp(-h, h) - u).hypot(v);
            if dist >= e.length {
                let hh = h;
                for (q, (&x, &w)) in gauss.nodes.iter().zip(&gauss.weights).enumerate() {
                    let s = hh * x;
                    let lnr = 0.5 * ((s - u) * (s - u) + v * v).ln();
                    let wq = w * hh * lnr;
                    let t = &table[j][q * nm..(q + 1) * nm];
                    for m in 0..nm {
                        row[m] += wq * t[m];
                    }
                }
            } else {
                let r = if dist == 0.0 { &singular } else { &gauss };
                log_weighted_points(p, e, r, &mut |s, wq| {
                    let xq = e.at(s)[0];
                    for m in 0..nm {
                        row[m] += wq * (modes.value(m, xq) - centre[j][m]);
                    }
                });
            }
        }
    };
    let rows: Vec<Vec<f64>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let p = mesh.elements[i].centre;
            let mut row = vec![0.0; nm];
            add_row(p, kernel.ln_length(), &mut row);
            if let Some((q, ln_len)) = kernel.image(p) {
                add_row(q, ln_len, &mut row);
            }
            row
        })
        .collect();
    Mat::from_fn(n, nm, |i, m| rows[i][m])
}

/// [`gtilde`] with the far-field quadrature as a matrix product: for the
/// rows in a block, W (rows × 16 N_S, the weights w·ln r of every Gauss
/// point of every interface element at least one element length away)
/// times the table of (f − f_c) at those points (16 N_S × M_f), and the
/// centre part as (∫ ln r) times f_c; near pairs by the same log-weighted
/// points, with f − f_c interpolated through each element's Gauss nodes
/// where the modes are smooth on it; the rows of the mirror half from their
/// mirror images. Equal to [`gtilde`] to round-off (tested).
pub fn gtilde_by_products(mesh: &Mesh, modes: &BeamModes, rule: GtildeRule, r0: f64) -> Mat<f64> {
    gtilde_by_products_with(mesh, modes, rule, &Kernel::deep(r0))
}

/// [`gtilde_by_products`] with any kernel: over a bed every row is also
/// summed from its collocation point's image (every pair far there, so
/// its weights join the same products).
pub fn gtilde_by_products_with(
    mesh: &Mesh,
    modes: &BeamModes,
    rule: GtildeRule,
    kernel: &Kernel,
) -> Mat<f64> {
    use crate::numerics::linalg::product;
    use rayon::prelude::*;
    let n = mesh.len();
    let nm = modes.len();
    let ln_r0 = kernel.ln_length();
    let ln_image = kernel.image([0.0, 0.0]).map(|(_, l)| l);
    let gauss = Rule::gauss(16);
    let singular = Rule::gauss(24);
    let nq = gauss.nodes.len();
    let interface: Vec<_> = mesh.elements[mesh.interface.clone()].to_vec();
    let ns = interface.len();
    let centre = Mat::from_fn(ns, nm, |j, m| modes.value(m, interface[j].centre[0]));
    let tabulate = |rule: &Rule| {
        let nq = rule.nodes.len();
        Mat::from_fn(ns * nq, nm, |jq, m| {
            let (j, q) = (jq / nq, jq % nq);
            let e = &interface[j];
            let xq = e.at(0.5 * e.length * rule.nodes[q])[0];
            modes.value(m, xq) - centre[(j, m)]
        })
    };
    let table = tabulate(&gauss);
    // Per mode: Σ_j ln R0 ∫ f_m (and the centre rule's correction).
    let constant: Vec<f64> = (0..nm)
        .map(|m| {
            interface
                .iter()
                .enumerate()
                .map(|(j, e)| {
                    let int = modes.integral(m, e.start[0], e.end[0]);
                    let c = if rule == GtildeRule::Centre {
                        -ln_r0 * centre[(j, m)] * e.length
                    } else {
                        -ln_r0 * int
                    };
                    match ln_image {
                        None => c,
                        Some(l) if rule == GtildeRule::Centre => c - l * centre[(j, m)] * e.length,
                        Some(l) => c - l * int,
                    }
                })
                .sum()
        })
        .collect();
    // Near pairs by interpolation where the modes are smooth on every
    // element: the highest wavenumber k (≤ μ_max/a) times the half length h
    // at most 0.8 bounds the degree-15 interpolation error by
    // (kh)¹⁶/16! < 2e-15 of the mode's size; else the modes themselves.
    let k_max = modes.roots().iter().fold(0.0f64, |m, &r| m.max(r)) / modes.half_length();
    let h_max = interface.iter().fold(0.0f64, |m, e| m.max(0.5 * e.length));
    let smooth = k_max * h_max <= 0.8;
    let lagrange = (nq == 16 && smooth).then(|| Lagrange::new(&gauss.nodes));
    // Pairs at least 3 element lengths apart take 8 Gauss points where the
    // modes are smooth: ln r is analytic in the Bernstein ellipse of
    // parameter ρ ≥ 7 + √48 ≈ 13.9 around the element, so the rule's error
    // is O(ρ⁻¹⁶) ≈ 5e-19, and f − f_c's degree-16 Taylor term is
    // (kh)¹⁶/16! < 2e-15. Half the logarithms and half the product of the
    // far field, which is most of the pairs. Closer pairs keep 16 points.
    let far_rule = if smooth {
        Rule::gauss(8)
    } else {
        gauss.clone()
    };
    let nq_far = far_rule.nodes.len();
    let far_table = if smooth {
        tabulate(&far_rule)
    } else {
        table.clone()
    };
    const ROWS: usize = 128;
    // The boundary and the interface are mirror-symmetric about X = 0 and
    // each mode is even or odd: G̃ of row n−1−i is G̃ of row i times the
    // mode's parity. Only the first half of the rows is integrated.
    let half = n.div_ceil(2);
    let parity: Vec<f64> = (0..nm)
        .map(|m| if modes.is_symmetric(m) { 1.0 } else { -1.0 })
        .collect();
    let blocks: Vec<Mat<f64>> = (0..half.div_ceil(ROWS))
        .into_par_iter()
        .map(|b| {
            let rows = b * ROWS..((b + 1) * ROWS).min(half);
            let nr = rows.len();
            let mut il = Mat::<f64>::zeros(nr, ns);
            let mut w = Mat::<f64>::zeros(
                nr,
                if rule == GtildeRule::Exact {
                    ns * nq_far
                } else {
                    0
                },
            );
            // Closer pairs, with the point's distance to the element, or
            // its element coordinates (u, v) (from the classification).
            let mut near: Vec<(usize, usize, f64, Point)> = Vec::new();
            let mut middle: Vec<(usize, usize, f64, f64)> = Vec::new();
            for (r, i) in rows.clone().enumerate() {
                let centre_i = mesh.elements[i].centre;
                // The point itself, and over a bed its image: their
                // integrals add (from zero, so deep water's are as before).
                let image = kernel.image(centre_i).map(|(q, _)| q);
                for p in std::iter::once(centre_i).chain(image) {
                    for (j, e) in interface.iter().enumerate() {
                        if rule != GtildeRule::Exact {
                            il[(r, j)] += element_integrals(p, e).0;
                            continue;
                        }
                        let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
                        let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
                        let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
                        let h = 0.5 * e.length;
                        let dist = (u.clamp(-h, h) - u).hypot(v);
                        if dist >= 3.0 * e.length || (!smooth && dist >= e.length) {
                            // ∫ ln r over the element is the same rule's sum.
                            let mut int = 0.0;
                            for (q, (&x, &wt)) in
                                far_rule.nodes.iter().zip(&far_rule.weights).enumerate()
                            {
                                let s = h * x;
                                let wq = wt * h * 0.5 * ((s - u) * (s - u) + v * v).ln();
                                w[(r, j * nq_far + q)] += wq;
                                int += wq;
                            }
                            il[(r, j)] += int;
                            continue;
                        }
                        il[(r, j)] += element_integrals(p, e).0;
                        if dist >= e.length {
                            middle.push((r, j, u, v));
                        } else {
                            near.push((r, j, dist, p));
                        }
                    }
                }
            }
            let mut out = product(il.as_ref(), centre.as_ref());
            if rule == GtildeRule::Exact {
                let far = product(w.as_ref(), far_table.as_ref());
                for m in 0..nm {
                    for r in 0..nr {
                        out[(r, m)] += far[(r, m)];
                    }
                }
                // Between one and three lengths: 16 points on the table's
                // own nodes.
                for &(r, j, u, v) in &middle {
                    let h = 0.5 * interface[j].length;
                    for (q, (&x, &wt)) in gauss.nodes.iter().zip(&gauss.weights).enumerate() {
                        let s = h * x;
                        let wq = wt * h * 0.5 * ((s - u) * (s - u) + v * v).ln();
                        for m in 0..nm {
                            out[(r, m)] += wq * table[(j * nq + q, m)];
                        }
                    }
                }
                for &(r, j, dist, p) in &near {
                    let e = &interface[j];
                    let rl = if dist == 0.0 { &singular } else { &gauss };
                    if let Some(lagrange) = &lagrange {
                        // f − f_c as its interpolant through the element's
                        // Gauss nodes (the `table`): the log-weighted points
                        // fold into one weight per node, and the modes are
                        // never evaluated here.
                        let h = 0.5 * e.length;
                        let mut wl = [0.0; 16];
                        let mut basis = [0.0; 16];
                        log_weighted_points(p, e, rl, &mut |s, wq| {
                            lagrange.basis(s / h, &mut basis);
                            for (w, b) in wl.iter_mut().zip(&basis) {
                                *w += wq * b;
                            }
                        });
                        for (q, &w) in wl.iter().enumerate() {
                            for m in 0..nm {
                                out[(r, m)] += w * table[(j * nq + q, m)];
                            }
                        }
                    } else {
                        log_weighted_points(p, e, rl, &mut |s, wq| {
                            let xq = e.at(s)[0];
                            for m in 0..nm {
                                out[(r, m)] += wq * (modes.value(m, xq) - centre[(j, m)]);
                            }
                        });
                    }
                }
            }
            for m in 0..nm {
                for r in 0..nr {
                    out[(r, m)] += constant[m];
                }
            }
            out
        })
        .collect();
    Mat::from_fn(n, nm, |i, m| {
        if i < half {
            blocks[i / ROWS][(i % ROWS, m)]
        } else {
            let k = n - 1 - i;
            parity[m] * blocks[k / ROWS][(k % ROWS, m)]
        }
    })
}

/// The Lagrange basis through fixed nodes on [−1, 1], evaluated in the
/// barycentric form (stable for Gauss–Legendre nodes).
struct Lagrange {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl Lagrange {
    fn new(nodes: &[f64]) -> Lagrange {
        let weights = (0..nodes.len())
            .map(|q| {
                1.0 / (0..nodes.len())
                    .filter(|&k| k != q)
                    .map(|k| nodes[q] - nodes[k])
                    .product::<f64>()
            })
            .collect();
        Lagrange {
            nodes: nodes.to_vec(),
            weights,
        }
    }

    /// L_q(x) for every node q into `out`.
    fn basis(&self, x: f64, out: &mut [f64]) {
        if let Some(q) = self.nodes.iter().position(|&n| n == x) {
            out.iter_mut().for_each(|o| *o = 0.0);
            out[q] = 1.0;
            return;
        }
        let mut sum = 0.0;
        for ((o, &n), &w) in out.iter_mut().zip(&self.nodes).zip(&self.weights) {
            *o = w / (x - n);
            sum += *o;
        }
        out.iter_mut().for_each(|o| *o /= sum);
    }
}
