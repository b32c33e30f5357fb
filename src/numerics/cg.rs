//! Conjugate gradients for symmetric positive definite operators given
//! as products (the plane water's masked single layer, whose product is
//! an FFT and whose matrix is never formed).

/// The work vectors of one CG solve of size n, kept from solve to solve so
/// that a time step allocates nothing.
#[derive(Debug, Clone)]
pub struct CgWork {
    r: Vec<f64>,
    p: Vec<f64>,
    ap: Vec<f64>,
    z: Vec<f64>,
}

impl CgWork {
    /// Work for systems of size `n`.
    pub fn new(n: usize) -> CgWork {
        CgWork {
            r: vec![0.0; n],
            p: vec![0.0; n],
            ap: vec![0.0; n],
            z: vec![0.0; n],
        }
    }
}

/// Solve `A x = b` for an SPD `A` given by `apply(x, out)` (out = A x),
/// from `x = 0`, to `‖r‖ ≤ tol ‖b‖` or `max_iter` iterations. Returns the
/// iterations taken, or `Err(relative residual)` if it did not converge.
/// The order of every sum is fixed: the same bits on every run.
pub fn conjugate_gradient(
    apply: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
) -> Result<usize, f64> {
    conjugate_gradient_in(&mut CgWork::new(b.len()), apply, b, x, tol, max_iter)
}

/// [`conjugate_gradient`] in caller-held work vectors (of `b`'s size).
pub fn conjugate_gradient_in(
    work: &mut CgWork,
    apply: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
) -> Result<usize, f64> {
    preconditioned_cg_in(
        work,
        apply,
        |r, z| z.copy_from_slice(r),
        b,
        x,
        tol,
        max_iter,
    )
}

/// Preconditioned CG: `precondition(r, z)` applies an SPD approximation of
/// A⁻¹ (z = P⁻¹ r). The stopping test is on the true residual ‖r‖ ≤ tol ‖b‖.
pub fn preconditioned_cg_in(
    work: &mut CgWork,
    mut apply: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
) -> Result<usize, f64> {
    let n = b.len();
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    x.iter_mut().for_each(|v| *v = 0.0);
    let CgWork { r, p, ap, z } = work;
    debug_assert_eq!(r.len(), n);
    r.copy_from_slice(b);
    precondition(r, z);
    p.copy_from_slice(z);
    let b_norm = dot(b, b).sqrt();
    if b_norm == 0.0 {
        return Ok(0);
    }
    let mut rz = dot(r, z);
    for it in 0..max_iter {
        if dot(r, r).sqrt() <= tol * b_norm {
            return Ok(it);
        }
        apply(p, ap);
        let alpha = rz / dot(p, ap);
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        precondition(r, z);
        let rz_new = dot(r, z);
        let beta = rz_new / rz;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
        rz = rz_new;
    }
    let rr = dot(r, r);
    if rr.sqrt() <= tol * b_norm {
        Ok(max_iter)
    } else {
        Err(rr.sqrt() / b_norm)
    }
}
