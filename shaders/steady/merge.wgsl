// bristle steady shader, stage merge: the sort and merge of a point's split edges.
// CPU twin: src/steady/patch.rs (merge of split points).
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

fn merge_edges(q: u32, n: u32, track: bool) {
    let eb = q * MAX_EDGES;
    let nb = q * MAX_NEW;
    var ne = sh_nedges[q];
    var old: array<real, MAX_EDGES>;
    let on = ne;
    var copied = 0u;
    if (track) {
        for (var i = 0u; i < on; i++) {
            old[i] = sh_edges[eb + i];
            copied += 1u;
        }
    }
    // Every loop counted: a loop cut short (llvmpipe's work cap) fails the point.
    var ran = 0u;
    var want = n;
    for (var i = 0u; i < n; i++) {
        ran += 1u;
        if (ne < MAX_EDGES) {
            sh_edges[eb + ne] = sh_new[nb + i];
            ne += 1u;
        } else {
            atomicStore(&sh_ovf[q], 1u);
        }
    }
    // Insertion sort; then each cluster closer than the tolerance becomes the midpoint of
    // its first and last member, or the outer end it reaches (mirror-invariant, as the CPU).
    if (ne > 1u) { want += ne - 1u; }
    for (var i = 1u; i < ne; i++) {
        ran += 1u;
        let key = sh_edges[eb + i];
        var j = i;
        loop {
            if (j == 0u || sh_edges[eb + j - 1u] <= key) { break; }
            sh_edges[eb + j] = sh_edges[eb + j - 1u];
            j -= 1u;
        }
        sh_edges[eb + j] = key;
    }
    let lo = map_lo();
    let hi = map_hi();
    let tol = TOL_EDGE_R * (hi - lo);
    var m = 0u;
    var first = sh_edges[eb];
    want += ne;
    for (var i = 1u; i <= ne; i++) {
        ran += 1u;
        // A cluster ends at i - 1 where the gap to the next edge exceeds the tolerance.
        var split = i == ne;
        if (!split) { split = sh_edges[eb + i] - sh_edges[eb + i - 1u] > tol; }
        if (split) {
            let last = sh_edges[eb + i - 1u];
            var nxt = last;
            if (i < ne) { nxt = sh_edges[eb + i]; }
            var e = 0.5 * (first + last);
            if (first - lo <= tol) { e = lo; } else if (hi - last <= tol) { e = hi; }
            // m <= i - 1: the write never reaches an edge still to be read.
            sh_edges[eb + m] = e;
            m += 1u;
            first = nxt;
        }
    }
    sh_nedges[q] = m;
    // A merge cut short (llvmpipe's cap on an invocation's loop work) must not pass for a
    // result: the edges must run from lo to hi, strictly increasing.
    var ok = m >= 2u && sh_edges[eb] == lo && sh_edges[eb + m - 1u] == hi;
    if (m > 1u) { want += m - 1u; }
    for (var k = 1u; k < m; k++) {
        ran += 1u;
        if (!(sh_edges[eb + k] > sh_edges[eb + k - 1u])) { ok = false; }
    }
    if (ran != want) { ok = false; }
    if (track && ok) {
        let om = sh_fmask[q];
        var nm = vec2<u32>(0u);
        var o = 0u;
        var kept = 0u;
        var swept = 0u;
        var intact = true;
        for (var j = 0u; j + 1u < m; j++) {
            swept += 1u;
            let a = sh_edges[eb + j];
            let b = sh_edges[eb + j + 1u];
            let mid = 0.5 * (a + b);
            for (var it = 0u; it < MAX_EDGES && o + 2u < on && old[o + 1u] <= mid; it++) {
                o += 1u;
            }
            // Checked, not trusted: a loop cut short leaves o behind.
            if (!(old[o] <= mid && mid <= old[o + 1u])) { intact = false; }
            if (mask_has(om, o)) {
                nm = mask_set(nm, j);
            } else {
                kept += 1u;
                if (a != old[o] || b != old[o + 1u]) { intact = false; }
            }
        }
        if (copied != on || swept + 1u != m
            || kept + countOneBits(om.x) + countOneBits(om.y) + 1u != on) {
            intact = false;
        }
        if (!intact) {
            // A new edge merged with an old one and moved a kept piece (possible where a piece
            // is narrower than the merge tolerance), or a loop was cut short: every piece is
            // solved again, none kept.
            nm = vec2<u32>(0u);
            for (var j = 0u; j + 1u < m; j++) { nm = mask_set(nm, j); }
            sh_kept[q] = vec4<real>(0.0);
        }
        sh_fmask[q] = nm;
    }
    if (!ok) { atomicStore(&sh_ovf[q], 1u); }
}

// A line's (F_x, F_y, M_z^D) per unit width in SI, N/m and N m/m (the CPU's LineForces).
