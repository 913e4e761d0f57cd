// bristle steady shader, stage search: the zone-change search (bisection of the line signature, early stop where the jump is located) and the sums of the pieces.
// CPU twin: src/steady/patch.rs (the jump search, the sums of the pieces, companion_edges).
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

fn line_si(y: real, lo: LineOut) -> vec3<real> {
    let x0 = x0_of(y);
    let s = P.p0 * x0;
    return vec3<real>(lo.fx * s, lo.fy * s, (x0 * lo.mu - y * lo.fx) * s);
}

// Whether a jump search may stop at the bracket of width w whose ends' lines (those of the
// midpoints that last moved them) are ea and eb, sig 1 where evaluated (as the CPU's
// jump_located).
fn jump_located(ea: LineRec, eb: LineRec, w: real) -> bool {
    if (ea.sig != 1u || eb.sig != 1u) { return false; }
    let d = max(max(abs(ea.fx - eb.fx), abs(ea.fy - eb.fy)), abs(ea.mz - eb.mz) / P.a);
    return w <= P.jump_cap && d * w <= P.jump;
}

// Whether the search of the pair whose end lines sit at pool slots ea, ea + 1 is done at the
// bracket [a, b]: at the floor tol, or the jump located (the CPU's loop condition).
fn search_done(ea: u32, a: real, b: real, tol: real) -> bool {
    return abs(b - a) <= tol || jump_located(sh_lines[ea], sh_lines[ea + 1u], abs(b - a));
}

fn line_at(q: u32, v: real, w: real, sx: real, sy: real, phi: real) -> LineRec {
    let yj = map_y(v);
    let lo = solve_line(yj.x, sx, sy, phi);
    if (lo.ok == 1u) {
        atomicAdd(&sh_done[q], 1u);
    }
    let f = line_si(yj.x, lo);
    var r: LineRec;
    r.v = v;
    r.w = w * yj.y;
    r.fx = f.x;
    r.fy = f.y;
    r.mz = f.z;
    r.adh = lo.adh * x0_of(yj.x);
    r.sig = lo.sig;
    r.lead = lo.lead;
    return r;
}

// Whether this invocation's loops still run (see store_point): one iteration of a loop
// whose trip count, min(P.count, 1) = 1, is not a compile-time constant.
fn canary_alive() -> bool {
    var ran = 0u;
    for (var z = 0u; z < min(P.count, 1u); z++) {
        ran += 1u;
    }
    return ran == 1u;
}

// A point's output record: (fx, fy, mz_d, adhesion area), lines solved, splits (or
// STATUS_UNFINISHED); no lane work.
fn slip_out(t: vec4<real>, lines: u32, splits: u32) -> SlipOut {
    return SlipOut(t.x, t.y, t.z, t.w, lines, splits, 0u, 0u, t.x, t.y, t.z, t.x, t.y, t.z, 0.0, 0.0);
}

// The point of the current wave that slot s belongs to (PTS if none: a loop cut short).
fn point_of(s: u32, wlo: u32, whi: u32) -> u32 {
    for (var q = wlo; q < whi; q++) {
        if (sh_cnt[q] > 0u && s >= sh_off[q] && s < sh_off[q] + sh_cnt[q]) {
            return q;
        }
    }
    return PTS;
}

fn mask_has(m: vec2<u32>, p: u32) -> bool {
    if (p < 32u) { return ((m.x >> p) & 1u) == 1u; }
    return ((m.y >> (p - 32u)) & 1u) == 1u;
}

fn mask_set(m: vec2<u32>, p: u32) -> vec2<u32> {
    if (p < 32u) { return vec2<u32>(m.x | (1u << p), m.y); }
    return vec2<u32>(m.x, m.y | (1u << (p - 32u)));
}

// The piece of the k-th set bit of m (64 if none: k out of range, or a loop cut short).
fn nth_piece(m: vec2<u32>, k: u32) -> u32 {
    var w = m.x;
    var base = 0u;
    var kk = k;
    let c0 = countOneBits(m.x);
    if (kk >= c0) {
        w = m.y;
        base = 32u;
        kk -= c0;
    }
    // Clear the kk lowest set bits.
    var cleared = 0u;
    for (var i = 0u; i < kk && w != 0u; i++) {
        w &= w - 1u;
        cleared += 1u;
    }
    if (w == 0u || cleared != kk) { return 64u; }
    return base + firstTrailingBit(w);
}

// Kahan sum of (fx, fy, mz, adh) * w over the point q's lines of the wave, taken in
// mirrored pairs (i, n - 1 - i) from the outside in: a mirrored problem gives the mirrored
// sums bit for bit (as the CPU). With `skip`, the lines of the pieces in sh_fmask[q] count
// zero (the first pass's sum of the pieces the second pass leaves whole). The point's lane
// only; a sum cut short makes the point unfinished.
fn sum_lines(q: u32, skip: bool) -> vec4<real> {
    let base = sh_off[q];
    let n = sh_cnt[q];
    let nodes = P.nodes;
    let mask = sh_fmask[q];
    var s = vec4<real>(0.0);
    var comp = vec4<real>(0.0);
    // Counted: a lane whose work llvmpipe has spent ends its loops silently; a sum cut short
    // must make the point unfinished, not wrong.
    var summed = 0u;
    for (var i = 0u; 2u * i < n; i++) {
        summed += 1u;
        let r = sh_lines[base + i];
        var pair = vec4<real>(0.0);
        if (!(skip && mask_has(mask, i / nodes))) {
            pair = vec4<real>(r.fx, r.fy, r.mz, r.adh) * r.w;
        }
        let j = n - 1u - i;
        if (j != i && !(skip && mask_has(mask, j / nodes))) {
            let t = sh_lines[base + j];
            pair = pair + vec4<real>(t.fx, t.fy, t.mz, t.adh) * t.w;
        }
        let term = pair - comp;
        let t = s + term;
        comp = (t - s) - term;
        s = t;
    }
    if (summed != (n + 1u) / 2u) {
        atomicStore(&sh_ovf[q], 1u);
    }
    return s;
}

// The point q's result from the lines of the wave (and, in the second pass, the first
// pass's sum of the pieces it kept).
fn reduce_point(q: u32, which: u32) {
    var s = sum_lines(q, false);
    if (which == 2u) { s = sh_kept[q] + s; }
    sh_tot[q] = s;
    sh_summed[q] = 1u;
}

// The point q's zone-sequence changes between neighbouring lines of its first pass (its
// lane only): the pairs to bisect, from the end with the smaller signature (as the CPU).
fn scan_pairs(q: u32) {
    let base = sh_off[q];
    let total = sh_cnt[q];
    let eb = q * MAX_EDGES;
    let nedges = sh_nedges[q];
    var np = 0u;
    let nodes = P.nodes;
    var mask = vec2<u32>(0u);
    // Counted: a loop cut short by llvmpipe's work cap must not pass.
    var scanned = 0u;
    var inner = 0u;
    var compared = 0u;
    for (var i = 0u; i + 1u < total; i++) {
        scanned += 1u;
        let l = sh_lines[base + i];
        let r = sh_lines[base + i + 1u];
        if (l.sig == r.sig) { continue; }
        compared += 1u;
        var between = false;
        for (var e = 0u; e < nedges; e++) {
            inner += 1u;
            if (sh_edges[eb + e] > l.v && sh_edges[eb + e] < r.v) { between = true; }
        }
        if (between && l.lead != r.lead) { continue; }
        if (np < MAX_NEW) {
            let k = q * MAX_NEW + np;
            if (l.sig <= r.sig) {
                sh_pair_lo[k] = l.v;
                sh_pair_hi[k] = r.v;
                sh_pair_sig[k] = l.sig;
            } else {
                sh_pair_lo[k] = r.v;
                sh_pair_hi[k] = l.v;
                sh_pair_sig[k] = r.sig;
            }
            sh_pair_left[k] = 40u;
            np += 1u;
            // The change lies between the two lines: the pieces that hold them are solved
            // again in the second pass (the others are kept, as the CPU keeps its panels).
            mask = mask_set(mask_set(mask, i / nodes), (i + 1u) / nodes);
        } else {
            atomicStore(&sh_ovf[q], 1u);
        }
    }
    if (scanned + 1u < total || inner != compared * nedges) {
        atomicStore(&sh_ovf[q], 1u);
    }
    sh_np[q] = np;
    sh_fmask[q] = mask;
    if (np > 0u) { sh_kept[q] = sum_lines(q, true); }
}

// The lines companion's edges from the solution's (the point's lane; as the CPU's
// `marched_patch` estimate): with even panels, the solution's edges without the uniform ones
// of odd index; with odd panels, without any uniform edge, and the uniform edges of
// P.c_panels added.
fn companion_edges(q: u32) {
    let eb = q * MAX_EDGES;
    let n = sh_nedges[q];
    let bp = P.panels;
    let even = bp % 2u == 0u;
    var m = 0u;
    var ran = 0u;
    var want = n;
    for (var k = 0u; k < n; k++) {
        ran += 1u;
        let e = sh_edges[eb + k];
        var drop = false;
        want += bp + 1u;
        for (var i = 0u; i <= bp; i++) {
            ran += 1u;
            if ((!even || i % 2u == 1u) && e == sym_point(i, bp)) { drop = true; }
        }
        if (!drop) {
            sh_edges[eb + m] = e;
            m += 1u;
        }
    }
    sh_nedges[q] = m;
    if (ran != want) { atomicStore(&sh_ovf[q], 1u); }
    if (even) { return; }
    let cp = P.c_panels;
    if (cp + 1u > MAX_NEW) {
        atomicStore(&sh_ovf[q], 1u);
        return;
    }
    for (var j = 0u; j <= cp; j++) {
        sh_new[q * MAX_NEW + j] = sym_point(j, cp);
    }
    merge_edges(q, cp + 1u, false);
}

// One pass over the lines of the points that need it (pass 1: every marched point; pass 2:
// the points whose search split a panel; pass 3, a companion's: every piece of its edges),
// in waves that fit the pool. In uniform control flow.
