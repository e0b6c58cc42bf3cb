//! Limited-memory BFGS with a backtracking line search on the Armijo (sufficient decrease)
//! condition. The Wolfe curvature condition is not checked; instead a correction pair is kept
//! only when its curvature `sᵀy` is positive, which keeps the inverse Hessian approximation
//! positive definite. All buffers are allocated once in [`Lbfgs::new`]; an iteration allocates
//! nothing. Deterministic: the same start and objective give the same iterates.

/// The sufficient-decrease constant `c₁` of the Armijo condition
/// `f(x + a d) ≤ f(x) + c₁ a ∇fᵀd`.
pub const ARMIJO_C1: f64 = 1e-4;
/// The first step (and any restart along steepest descent) is `FIRST_STEP / ‖g‖∞` times `−g`:
/// about this long in the largest coordinate.
pub const FIRST_STEP: f64 = 1e-2;
/// The line search tries steps 1, ½, ¼, … this many times before it fails.
pub const HALVINGS: usize = 30;
/// A correction pair is kept only when its curvature `sᵀy` exceeds this.
pub const CURVATURE_MIN: f64 = 1e-12;
/// Converged: the relative decrease stayed below the tolerance on this many iterations in a
/// row. One small decrease is not enough: the first step (about [`FIRST_STEP`] long, before
/// L-BFGS has any curvature) can decrease little on a problem far from its minimum.
pub const STALL_ITERATIONS: usize = 3;

/// Why a minimisation stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The relative decrease of the objective stayed below the tolerance for
    /// [`STALL_ITERATIONS`] iterations in a row.
    Converged,
    /// The gradient norm fell below the tolerance.
    SmallGradient,
    MaxIterations,
    /// The caller asked to stop (cancel).
    Cancelled,
    /// No step along the search direction decreased the objective.
    LineSearchFailed,
}

/// Settings of the minimiser.
#[derive(Clone, Copy, Debug)]
pub struct LbfgsSettings {
    /// Pairs of correction vectors kept.
    pub memory: usize,
    pub max_iterations: usize,
    /// Stop when `(f_prev − f) / max(|f|, 1) < tolerance` on [`STALL_ITERATIONS`] iterations
    /// in a row.
    pub tolerance: f64,
    /// Stop when `‖g‖∞ < gradient_tolerance`.
    pub gradient_tolerance: f64,
}

impl Default for LbfgsSettings {
    fn default() -> Self {
        LbfgsSettings {
            memory: 8,
            max_iterations: 100,
            tolerance: 1e-6,
            gradient_tolerance: 1e-9,
        }
    }
}

/// The minimiser's state and buffers.
pub struct Lbfgs {
    n: usize,
    settings: LbfgsSettings,
    s: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    rho: Vec<f64>,
    alpha: Vec<f64>,
    /// Ring buffer position and fill.
    head: usize,
    len: usize,
    g: Vec<f64>,
    g_new: Vec<f64>,
    d: Vec<f64>,
    x_new: Vec<f64>,
    /// Scratch for the preconditioned scaling `M⁻¹ y`.
    hy: Vec<f64>,
}

/// `q ← M⁻¹ q`: the inverse of an approximate Hessian, applied in place (see
/// [`Lbfgs::minimize`]).
pub type Precondition<'a> = &'a mut dyn FnMut(&mut [f64]);

impl Lbfgs {
    pub fn new(n: usize, settings: LbfgsSettings) -> Self {
        let m = settings.memory.max(1);
        Lbfgs {
            n,
            settings,
            s: vec![vec![0.0; n]; m],
            y: vec![vec![0.0; n]; m],
            rho: vec![0.0; m],
            alpha: vec![0.0; m],
            head: 0,
            len: 0,
            g: vec![0.0; n],
            g_new: vec![0.0; n],
            d: vec![0.0; n],
            x_new: vec![0.0; n],
            hy: vec![0.0; n],
        }
    }

    /// Minimise `f` from `x` (updated in place). `f(x, grad)` returns the value and writes the
    /// gradient. `each(iteration, value, x)` runs after every iteration and returns `false`
    /// to cancel; `cancelled()` is asked before every evaluation, so a cancel is honoured
    /// within one evaluation. Returns the final value, the iterations done, and why it stopped.
    ///
    /// With `precondition`, every step starts from `γ M⁻¹` instead of `γ I` (Nocedal & Wright,
    /// eq. 7.20, in the metric of `M`): `γ = sᵀy / yᵀM⁻¹y` of the newest correction pair, and
    /// the first step (or a restart) is the plain `−M⁻¹ g`, tried at length 1.
    pub fn minimize(
        &mut self,
        x: &mut [f64],
        mut f: impl FnMut(&[f64], &mut [f64]) -> f64,
        mut each: impl FnMut(usize, f64, &[f64]) -> bool,
        cancelled: impl Fn() -> bool,
        mut precondition: Option<Precondition>,
    ) -> (f64, usize, Stop) {
        assert_eq!(x.len(), self.n);
        self.len = 0;
        self.head = 0;
        let mut stalled = 0;
        let m = self.s.len();
        let mut fx = f(x, &mut self.g);
        if cancelled() {
            // The first evaluation may have been cut short: its gradient says nothing (a
            // small one is no convergence).
            return (fx, 0, Stop::Cancelled);
        }
        for it in 0..self.settings.max_iterations {
            if inf_norm(&self.g) < self.settings.gradient_tolerance {
                return (fx, it, Stop::SmallGradient);
            }
            // Two-loop recursion: d = −H g.
            self.d.copy_from_slice(&self.g);
            for k in 0..self.len {
                let i = (self.head + m - 1 - k) % m;
                let a = self.rho[i] * dot(&self.s[i], &self.d);
                self.alpha[i] = a;
                axpy(-a, &self.y[i], &mut self.d);
            }
            let gamma = match precondition.as_mut() {
                Some(h) => {
                    h(&mut self.d);
                    if self.len > 0 {
                        let i = (self.head + m - 1) % m;
                        self.hy.copy_from_slice(&self.y[i]);
                        h(&mut self.hy);
                        dot(&self.s[i], &self.y[i]) / dot(&self.y[i], &self.hy)
                    } else {
                        1.0
                    }
                }
                None if self.len > 0 => {
                    let i = (self.head + m - 1) % m;
                    dot(&self.s[i], &self.y[i]) / dot(&self.y[i], &self.y[i])
                }
                // First step: length about FIRST_STEP in the largest coordinate.
                None => FIRST_STEP / inf_norm(&self.g).max(1e-12),
            };
            self.d.iter_mut().for_each(|v| *v *= gamma);
            for k in (0..self.len).rev() {
                let i = (self.head + m - 1 - k) % m;
                let b = self.rho[i] * dot(&self.y[i], &self.d);
                axpy(self.alpha[i] - b, &self.s[i], &mut self.d);
            }
            self.d.iter_mut().for_each(|v| *v = -*v);
            let mut slope = dot(&self.g, &self.d);
            if slope >= 0.0 {
                // Not a descent direction: restart from (preconditioned) steepest descent.
                self.len = 0;
                match precondition.as_mut() {
                    Some(h) => {
                        self.d.copy_from_slice(&self.g);
                        h(&mut self.d);
                        self.d.iter_mut().for_each(|v| *v = -*v);
                    }
                    None => {
                        let scale = FIRST_STEP / inf_norm(&self.g).max(1e-12);
                        for (d, g) in self.d.iter_mut().zip(&self.g) {
                            *d = -g * scale;
                        }
                    }
                }
                slope = dot(&self.g, &self.d);
            }
            // Backtracking line search (Armijo), accepting the first sufficient decrease.
            let mut step = 1.0;
            let mut accepted = None;
            for _ in 0..HALVINGS {
                if cancelled() {
                    return (fx, it, Stop::Cancelled);
                }
                for i in 0..self.n {
                    self.x_new[i] = x[i] + step * self.d[i];
                }
                let f_new = f(&self.x_new, &mut self.g_new);
                if cancelled() {
                    // The evaluation may have been cut short: keep the last accepted point.
                    return (fx, it, Stop::Cancelled);
                }
                if f_new.is_finite() && f_new <= fx + ARMIJO_C1 * step * slope {
                    accepted = Some(f_new);
                    break;
                }
                step *= 0.5;
            }
            let Some(f_new) = accepted else {
                return (fx, it, Stop::LineSearchFailed);
            };
            // Store the correction pair when the curvature is positive.
            let i = self.head;
            let mut sy = 0.0;
            for k in 0..self.n {
                self.s[i][k] = self.x_new[k] - x[k];
                self.y[i][k] = self.g_new[k] - self.g[k];
                sy += self.s[i][k] * self.y[i][k];
            }
            if sy > CURVATURE_MIN {
                self.rho[i] = 1.0 / sy;
                self.head = (self.head + 1) % m;
                self.len = (self.len + 1).min(m);
            }
            x.copy_from_slice(&self.x_new);
            std::mem::swap(&mut self.g, &mut self.g_new);
            let decrease = fx - f_new;
            fx = f_new;
            if !each(it + 1, fx, x) {
                return (fx, it + 1, Stop::Cancelled);
            }
            if decrease / fx.abs().max(1.0) < self.settings.tolerance {
                stalled += 1;
                if stalled >= STALL_ITERATIONS {
                    return (fx, it + 1, Stop::Converged);
                }
            } else {
                stalled = 0;
            }
        }
        (fx, self.settings.max_iterations, Stop::MaxIterations)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

fn inf_norm(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimises_the_rosenbrock_function() {
        let mut x = vec![-1.2, 1.0, -1.2, 1.0];
        let settings = LbfgsSettings {
            max_iterations: 500,
            tolerance: 1e-14,
            gradient_tolerance: 1e-10,
            ..Default::default()
        };
        let (fx, _, stop) = Lbfgs::new(4, settings).minimize(
            &mut x,
            |x, g| {
                let mut f = 0.0;
                g.fill(0.0);
                for i in (0..x.len()).step_by(2) {
                    let (a, b) = (x[i], x[i + 1]);
                    f += 100.0 * (b - a * a).powi(2) + (1.0 - a).powi(2);
                    g[i] += -400.0 * a * (b - a * a) - 2.0 * (1.0 - a);
                    g[i + 1] += 200.0 * (b - a * a);
                }
                f
            },
            |_, _, _| true,
            || false,
            None,
        );
        assert!(fx < 1e-10, "f = {fx}, stop {stop:?}, x = {x:?}");
        for v in x {
            assert!((v - 1.0).abs() < 1e-4);
        }
    }

    #[test]
    fn cancel_stops_at_once() {
        let mut x = vec![3.0];
        let (_, it, stop) = Lbfgs::new(1, LbfgsSettings::default()).minimize(
            &mut x,
            |x, g| {
                g[0] = 2.0 * x[0];
                x[0] * x[0]
            },
            |_, _, _| false,
            || false,
            None,
        );
        assert_eq!((it, stop), (1, Stop::Cancelled));
    }

    /// On an ill-conditioned quadratic, `Σ cᵢ (xᵢ − 1)²` with `cᵢ` from 1 to 10⁶, the exact
    /// Hessian as preconditioner makes the first step the Newton step: it lands on the
    /// minimum at once, where plain L-BFGS needs many iterations.
    #[test]
    fn a_preconditioner_equal_to_the_hessian_solves_a_quadratic_in_one_step() {
        let n = 40;
        let c: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(6.0 * i as f64 / (n - 1) as f64))
            .collect();
        let settings = LbfgsSettings {
            max_iterations: 400,
            tolerance: 1e-15,
            gradient_tolerance: 1e-8,
            ..Default::default()
        };
        let f = |x: &[f64], g: &mut [f64]| {
            let mut v = 0.0;
            for i in 0..x.len() {
                v += c[i] * (x[i] - 1.0).powi(2);
                g[i] = 2.0 * c[i] * (x[i] - 1.0);
            }
            v
        };
        let run = |precondition: bool| {
            let mut x = vec![0.0; n];
            let mut inverse = |q: &mut [f64]| {
                for (q, c) in q.iter_mut().zip(&c) {
                    *q /= 2.0 * c;
                }
            };
            let h: Option<Precondition> = if precondition {
                Some(&mut inverse)
            } else {
                None
            };
            let (fx, it, stop) =
                Lbfgs::new(n, settings).minimize(&mut x, f, |_, _, _| true, || false, h);
            (fx, it, stop, x)
        };
        let (fx, it, stop, x) = run(true);
        assert!(fx < 1e-20, "preconditioned: f = {fx} after {it} ({stop:?})");
        assert!(it <= 2, "preconditioned: {it} iterations");
        assert!(x.iter().all(|v| (v - 1.0).abs() < 1e-9));
        let (_, plain, _, _) = run(false);
        assert!(
            plain > 10 * it,
            "plain L-BFGS took {plain} iterations, preconditioned {it}"
        );
    }

    /// Far from the minimum of `(x − 100)²`, the first step (0.01 long) decreases `f` by
    /// 2 · 10⁻⁴ of it, under a tolerance of 10⁻³: one small decrease does not stop the
    /// minimiser, which goes on to the minimum.
    #[test]
    fn one_small_first_decrease_is_not_convergence() {
        let settings = LbfgsSettings {
            tolerance: 1e-3,
            ..Default::default()
        };
        let mut x = vec![0.0];
        let (fx, it, stop) = Lbfgs::new(1, settings).minimize(
            &mut x,
            |x, g| {
                g[0] = 2.0 * (x[0] - 100.0);
                (x[0] - 100.0).powi(2)
            },
            |_, _, _| true,
            || false,
            None,
        );
        assert!(
            fx < 1e-6 && (x[0] - 100.0).abs() < 1e-3,
            "x = {x:?} after {it} ({stop:?})"
        );
    }
}
