// Precision prelude of the steady and general shaders (shaders/steady/, shaders/general.wgsl):
// f32 (portable; the default). Composed first by src/gpu/compose.rs.
alias real = f32;

const EPS_R: real = 1.1920929e-7;   // machine epsilon
const PROBE_R: real = 1e-6;         // first probe after a zone start, in u = x/x0
const BIG_T_R: real = 1e18;         // tan(δ/2) beyond which δ = π
const TOL_U_R: real = 1e-6;         // re-adhesion location, in u
const TOL_EDGE_R: real = 1e-6;      // merging split points, relative to the range
const TOL_SIG_R: real = 1e-6;       // bisection on the line signature, relative
const ATANH_LIM_R: real = 0.99999988;  // artanh's argument clamped inside ±this
const TOL_TH_R: real = 2e-6;        // a sliding direction's Newton step, rad
const FD_R: real = 4.9215666e-3;   // central differences' step, relative: the cube root of EPS_R

fn sin_r(x: real) -> real { return sin(x); }
fn cos_r(x: real) -> real { return cos(x); }
fn exp_r(x: real) -> real { return exp(x); }
fn log_r(x: real) -> real { return log(x); }
fn atan2_r(y: real, x: real) -> real { return atan2(y, x); }
fn asin_r(x: real) -> real { return asin(x); }
fn pow_r(b: real, e: real) -> real { return pow(b, e); }
fn len_r(v: vec2<real>) -> real { return length(v); }
