//! The Student t distribution: its tail probability and quantile, for confidence intervals.
//!
//! The tail is the regularized incomplete beta function (continued fraction, modified Lentz);
//! the quantile inverts it by safeguarded Newton steps. Golden tests hold it to scipy's
//! `t.ppf` at 1e-12 relative error up to a few hundred degrees of freedom (1e-10 at 1e6).

/// `ln Γ(x)` for `x > 0`, by the Lanczos approximation (g = 7, 9 terms; about 1e-15 relative).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEFFICIENTS: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection keeps the series in its accurate range.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = COEFFICIENTS[0];
    for (k, c) in COEFFICIENTS.iter().enumerate().skip(1) {
        sum += c / (x + k as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// Continued fraction of the incomplete beta function (Numerical Recipes' `betacf`, modified
/// Lentz); converges fast for `x < (a + 1) / (a + b + 2)`.
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-16;
    let nonzero = |v: f64| if v.abs() < TINY { TINY } else { v };
    // One Lentz step for the partial numerator `aa`: updates c and d, returns the factor of h.
    let step = |aa: f64, c: &mut f64, d: &mut f64| {
        *d = 1.0 / nonzero(1.0 + aa * *d);
        *c = nonzero(1.0 + aa / *c);
        *d * *c
    };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / nonzero(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=100_000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        h *= step(m * (b - m) * x / ((qam + m2) * (a + m2)), &mut c, &mut d);
        let delta = step(-(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)), &mut c, &mut d);
        h *= delta;
        if (delta - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// Stirling's remainder `ln Γ(x) - [(x - 1/2) ln x - x + ln(2π)/2]`, for `x >= 100` (error
/// below 1e-20 there).
fn stirling_remainder(x: f64) -> f64 {
    let x2 = x * x;
    (1.0 / 12.0 - (1.0 / 360.0 - (1.0 / 1260.0 - 1.0 / (1680.0 * x2)) / x2) / x2) / x
}

/// `ln B(a, b) = ln Γ(a) + ln Γ(b) - ln Γ(a + b)`. With one argument large, the two large
/// ln-gammas cancel catastrophically; their difference is then summed from Stirling's series.
fn ln_beta(a: f64, b: f64) -> f64 {
    let (small, big) = if a < b { (a, b) } else { (b, a) };
    if big < 100.0 {
        return ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b);
    }
    // ln Γ(big + small) - ln Γ(big), without forming either.
    let ratio = (big - 0.5) * (small / big).ln_1p() + small * (big + small).ln() - small
        + stirling_remainder(big + small)
        - stirling_remainder(big);
    ln_gamma(small) - ratio
}

/// The regularized incomplete beta `I_x(a, b)`, given `x`, `y = 1 - x` and their logarithms, so
/// that callers can supply each without cancellation.
fn regularized_beta(a: f64, b: f64, (x, ln_x): (f64, f64), (y, ln_y): (f64, f64)) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if y <= 0.0 {
        return 1.0;
    }
    let front = (a * ln_x + b * ln_y - ln_beta(a, b)).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_continued_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_continued_fraction(b, a, y) / b
    }
}

/// `P(T > t)` for `t >= 0` and `df` degrees of freedom: `I_x(df/2, 1/2) / 2` with
/// `x = df / (df + t²)`.
fn upper_tail(t: f64, df: f64) -> f64 {
    let t2 = t * t;
    let x = df / (df + t2);
    let y = t2 / (df + t2);
    let ln_x = -(t2 / df).ln_1p();
    0.5 * regularized_beta(df / 2.0, 0.5, (x, ln_x), (y, y.ln()))
}

/// Density of the Student t distribution at `t`.
fn density(t: f64, df: f64) -> f64 {
    // Γ((df+1)/2) / Γ(df/2) = Γ(1/2) / B(df/2, 1/2), and Γ(1/2)² = π.
    let ln = -ln_beta(df / 2.0, 0.5) - 0.5 * df.ln() - (df + 1.0) / 2.0 * (t * t / df).ln_1p();
    ln.exp()
}

/// The `p` quantile of the Student t distribution with `df` degrees of freedom (scipy's
/// `stats.t.ppf(p, df)`); `df` need not be an integer.
///
/// Returns NaN unless `0 < p < 1` and `df > 0` (both finite). One and two degrees of freedom use
/// the closed forms; others invert the tail probability (scipy agrees to 1e-12 relative for
/// `df <= 250`, 1e-10 at `df = 1e6`).
///
/// ```
/// let t = rerl_eval::student_t_quantile(0.975, 10.0);
/// assert!((t - 2.228138851986274).abs() < 1e-12);
/// ```
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    if !(p > 0.0 && p < 1.0 && df > 0.0 && df.is_finite()) {
        return f64::NAN;
    }
    if p == 0.5 {
        return 0.0;
    }
    // Work with the smaller tail, computed without cancellation (1 - p is exact for p >= 0.5).
    let (tail, sign) = if p < 0.5 { (p, -1.0) } else { (1.0 - p, 1.0) };
    if df == 1.0 {
        return sign * (std::f64::consts::PI * (0.5 - tail)).tan();
    }
    if df == 2.0 {
        let q = 2.0 * tail; // two-sided tail
        return sign * (2.0 / (q * (2.0 - q)) - 2.0).sqrt();
    }
    // Bracket the root of upper_tail(t) = tail, then Newton steps kept inside the bracket.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while upper_tail(hi, df) > tail {
        lo = hi;
        hi *= 2.0;
        if !hi.is_finite() {
            return sign * f64::INFINITY;
        }
    }
    let mut t = 0.5 * (lo + hi);
    for _ in 0..200 {
        let f = upper_tail(t, df) - tail;
        if f > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t + f / density(t, df);
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 1e-15 * t.abs() || hi - lo <= 1e-15 * hi {
            t = next;
            break;
        }
        t = next;
    }
    sign * t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_matches_factorials() {
        let mut factorial = 1.0_f64;
        for n in 1..30 {
            factorial *= n as f64;
            let got = ln_gamma(n as f64 + 1.0);
            assert!(
                (got - factorial.ln()).abs() <= 1e-13 * factorial.ln().max(1.0),
                "n = {n}"
            );
        }
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-14);
    }

    #[test]
    fn ln_beta_is_continuous_across_the_stirling_switch() {
        // Where both formulas are accurate they must agree.
        for a in [100.0, 150.5, 400.0] {
            let lanczos = ln_gamma(a) + ln_gamma(0.5) - ln_gamma(a + 0.5);
            let stirling = ln_beta(a, 0.5);
            assert!((lanczos - stirling).abs() < 1e-12, "a {a}: {lanczos} {stirling}");
        }
    }

    #[test]
    fn quantile_inverts_the_tail() {
        for df in [3.0, 7.5, 40.0] {
            for p in [0.6, 0.9, 0.975, 0.999] {
                let t = student_t_quantile(p, df);
                assert!((upper_tail(t, df) - (1.0 - p)).abs() < 1e-15, "p {p} df {df}");
            }
        }
    }

    #[test]
    fn quantile_is_antisymmetric_and_checks_its_domain() {
        // 1 - 0.975 is not exactly 0.025 in f64, hence the tolerance.
        let (low, high) = (student_t_quantile(0.025, 5.0), student_t_quantile(0.975, 5.0));
        assert!((low + high).abs() < 1e-14, "{low} {high}");
        for (p, df) in [
            (0.0, 3.0),
            (1.0, 3.0),
            (0.5, 0.0),
            (f64::NAN, 3.0),
            (0.9, f64::INFINITY),
        ] {
            assert!(student_t_quantile(p, df).is_nan());
        }
    }
}
