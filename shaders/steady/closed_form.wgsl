// bristle steady shader, stage closed_form: the phi = 0 closed form of a line (11.92)-(11.97).
// CPU twin: src/analytic.rs and src/steady/patch.rs (closed_form_patch).
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

// ---------------------------------------------------------------- phi = 0 closed form

// (int |t| dx, int x|t| dx, adhesion length) in SI, per unit width (11.92)-(11.97).
fn closed_line(sigma: real, x0: real) -> vec3<real> {
    if (!(x0 > 0.0)) { return vec3<real>(0.0, 0.0, 0.0); }
    if (sigma == 0.0) { return vec3<real>(0.0, 0.0, 2.0 * x0); }
    // Dimensionless: u = x/x0, stress / p0.
    let kap = P.kx * x0 / P.p0 * sigma;
    let us = clamp(kap / P.mu0 - 1.0, -1.0, 1.0);
    let d = 1.0 - us;
    let ta = 0.5 * kap * d * d;
    let ma = kap * ((1.0 - us * us) / 2.0 - (1.0 - us * us * us) / 3.0);
    let ts = P.mu1 * ((us - us * us * us / 3.0) + 2.0 / 3.0);
    let msl = P.mu1 * ((us * us / 2.0 - us * us * us * us / 4.0) - 0.25);
    let s = P.p0 * x0;
    return vec3<real>((ta + ts) * s, (ma + msl) * s * x0, d * x0);
}
