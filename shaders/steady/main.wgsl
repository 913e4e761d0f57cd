// bristle steady shader, stage main: the entry point: the workgroup's points through their phases.
// CPU twin: src/steady/patch.rs (solve) and src/gpu/steady.rs (the host).
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

@compute @workgroup_size(32)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) lid: u32) {
    let first = (wid.x + wid.y * nwg.x) * PTS;
    if (first >= P.count) {
        return;
    }
    let npts = min(PTS, P.count - first);
    if (COUNTING) {
        g_useful = 0u;
        g_capacity = 0u;
    }
    if (lid == 0u) { atomicStore(&sh_desync, 0u); }
    // The solution (P.mode 0) or a companion of its error estimate (1, 2: see companion_start).
    let solution = P.mode == 0u;
    start_points(lid, first, npts, solution);
    workgroupBarrier();
    if (solution) {
        leading_switches(lid, first, npts);
        if (lid < npts && sh_mode[lid] == MODE_MARCH) { spin_centre(lid, first); }
        workgroupBarrier();
    }
    // The first pass: every line of every marched point; the points without zone changes
    // are summed.
    march_pass(lid, first, npts, select(3u, 1u, solution));
    if (solution) {
        // 3. Other zone-sequence changes between neighbouring lines: bisect on the signature,
        // the pairs of every point at once.
        if (lid == 0u) { list_pairs(npts); }
        let npairs = workgroupUniformLoad(&sh_npairs);
        if (npairs > 0u) {
            jump_search(lid, first, npts, npairs);
            if (lid < npts && sh_np[lid] > 0u) { pair_edges(lid); }
            workgroupBarrier();
            // The second pass: the pieces that held a zone change solved again on the new
            // edges; the others are the first pass's (sh_kept), as the CPU keeps its panels.
            march_pass(lid, first, npts, 2u);
        }
    }
    write_result(lid, first, npts, solution);
}

// ---- each point on its lane: its state, its uniform edges, or its closed form (a
// companion's start: companion_start).
fn start_points(lid: u32, first: u32, npts: u32, solution: bool) {
    let panels = P.panels;
    if (lid < PTS) { reset_point(lid); }
    if (!solution) {
        companion_start(lid, first, npts);
    } else if (lid < PTS) {
        let q = lid;
        if (q < npts) {
            // Unfinished until the end says otherwise: on llvmpipe, lanes whose loop work ran
            // out (see sh_desync) may leave the workgroup waiting at a barrier it never
            // completes, and its last stores never happen.
            outs[first + q] = slip_out(vec4<real>(0.0), 0u, STATUS_UNFINISHED);
            let sl = slips[first + q];
            if (sl.phi == 0.0 && P.iso == 1u) {
                sh_mode[q] = MODE_CLOSED;
                closed_point(q, sl);
            } else {
                sh_mode[q] = MODE_MARCH;
                for (var i = 0u; i <= panels; i++) {
                    sh_edges[q * MAX_EDGES + i] = sym_point(i, panels);
                }
                sh_nedges[q] = panels + 1u;
            }
        }
    }
}

// Leading-edge switches (step 1 of the CPU's `Marcher`), point by point: sign changes of the
// cheap margin, bisected; the switches go to each point's new edges.
fn leading_switches(lid: u32, first: u32, npts: u32) {
    let panels = P.panels;
    let m = 16u * panels;
    var points_seen = 0u;
    for (var q = 0u; q < npts; q++) {
        points_seen += 1u;
        let sl = slips[first + q];
        if (sl.phi == 0.0 && P.iso == 1u) { continue; }
        for (var j = lid; j <= m; j += WG) {
            sh_le[j] = leading_margin(map_y(sym_point(j, m)).x, sl.sx, sl.sy, sl.phi);
        }
        workgroupBarrier();
        for (var j = lid + 1u; j <= m; j += WG) {
            let pa = sh_le[j - 1u] > 0.0;
            if (pa != (sh_le[j] > 0.0)) {
                // a where the margin is > 0, b where it is not (mirror-invariant, as the CPU).
                var a = sym_point(j - 1u, m);
                var b = sym_point(j, m);
                if (!pa) { a = sym_point(j, m); b = sym_point(j - 1u, m); }
                for (var it = 0u; it < 200u; it++) {
                    let cc = 0.5 * (a + b);
                    if (cc == a || cc == b) { break; }
                    if (leading_margin(map_y(cc).x, sl.sx, sl.sy, sl.phi) > 0.0) { a = cc; } else { b = cc; }
                }
                let k = atomicAdd(&sh_nnew[q], 1u);
                if (k < MAX_NEW) {
                    sh_new[q * MAX_NEW + k] = 0.5 * (a + b);
                } else {
                    atomicStore(&sh_ovf[q], 1u);
                }
            }
        }
        workgroupBarrier();
    }
    if (points_seen != npts) { atomicStore(&sh_desync, 1u); }
}

// The spin centre (step 2, as the CPU's `spin_centre`): the kink where lambda = 0, a new
// edge of the point where it lies in the patch; then the point's edges merged.
fn spin_centre(q: u32, first: u32) {
    let hi = map_hi();
    let sl = slips[first + q];
    var n = min(atomicLoad(&sh_nnew[q]), MAX_NEW);
    if (sl.phi != 0.0) {
        let yc = -sl.sx / sl.phi;
        let xc = sl.sy / sl.phi;
        if (abs(yc) < P.b && abs(xc) < x0_of(yc)) {
            var v = abs(yc);
            if (P.shape != SHAPE_RECTANGLE) { v = asin_r(clamp(v / P.b, -1.0, 1.0)); }
            if (v < hi) {
                if (yc < 0.0) { v = -v; }
                if (n < MAX_NEW) {
                    sh_new[q * MAX_NEW + n] = v;
                    n += 1u;
                } else {
                    atomicStore(&sh_ovf[q], 1u);
                }
            }
        }
    }
    sh_splits[q] = n;
    merge_edges(q, n, false);
}

// The pairs of lines of every point whose signatures differ, listed for the search (lane 0).
fn list_pairs(npts: u32) {
    var np = 0u;
    var listed = 0u;
    var want = 0u;
    for (var q = 0u; q < npts; q++) {
        if (atomicLoad(&sh_ovf[q]) != 0u) { sh_np[q] = 0u; }
        want += sh_np[q];
        for (var i = 0u; i < sh_np[q]; i++) {
            listed += 1u;
            sh_plist[np] = q * MAX_NEW + i;
            np += 1u;
        }
    }
    if (listed != want) {
        for (var q = 0u; q < npts; q++) { atomicStore(&sh_ovf[q], 1u); }
        np = 0u;
    }
    sh_npairs = np;
    sh_active = np;
}

// The bisections of every pair at once, all lanes but lane 0 (which walks the trees;
// llvmpipe caps the loop work of an invocation): each round, the lanes of a pair
// evaluate the midpoints of the first d levels of its bisection tree from the current
// bracket (2^d - 1 nodes, heap order), and the walk then takes d bisection steps with
// them. The same midpoints, the same decisions and the same brackets as one lane
// bisecting alone (the CPU's search), in 40/d rounds instead of 40. With more pairs
// than lanes, each lane takes several pairs a round (d = 1). A pair stops early, as
// the CPU's does, once its bracket is narrow and the forces of the lines at its ends
// show the jump located (jump_located): the pool, free between the passes, holds each
// tree node's line at its slot and each pair's two ends after the slots.
fn jump_search(lid: u32, first: u32, npts: u32, npairs: u32) {
    let lo = map_lo();
    let hi = map_hi();
    let tol = TOL_SIG_R * (hi - lo);
    let per = max((WG - 1u) / npairs, 1u);
    // depth: the most levels whose 2^d - 1 nodes fit the pair's lanes.
    let depth = 31u - countLeadingZeros(per + 1u);
    let nodes_per = (1u << depth) - 1u;
    let slots = npairs * per;
    let ends = slots;
    if (ends + 2u * npairs > MAX_LINES) {
        if (lid == 0u) {
            for (var q = 0u; q < npts; q++) { atomicStore(&sh_ovf[q], 1u); }
            sh_active = 0u;
        }
    } else {
        for (var e = lid; e < 2u * npairs; e += WG) { sh_lines[ends + e].sig = 0u; }
    }
    var round = 0u;
    var rounds_ended = false;
    loop {
        let searching = workgroupUniformLoad(&sh_active);
        if (searching == 0u || round >= 40u) {
            rounds_ended = true;
            break;
        }
        if (lid >= 1u) {
            evaluate_nodes(lid, first, slots, per, nodes_per, tol);
            count_line(round);
        }
        count_phase(lid);
        workgroupBarrier();
        if (lid == 0u) { walk_trees(npts, npairs, per, depth, ends, slots, tol); }
        round += 1u;
    }
    if (!rounds_ended) { atomicStore(&sh_desync, 1u); }
}

// A round's tree nodes, the lanes but lane 0 (see jump_search): each slot's midpoint line
// solved, its result (0: the bracket's signature, 1: not, 2: not evaluated) in sh_tree and
// its forces in its slot of the pool.
fn evaluate_nodes(lid: u32, first: u32, slots: u32, per: u32, nodes_per: u32, tol: real) {
    for (var sl = lid - 1u; sl < slots; sl += WG - 1u) {
        let j = sl / per;
        let k = sl % per;
        let pr = sh_plist[j];
        let q = pr / MAX_NEW;
        var res = 2u;
        if (k < nodes_per && sh_pair_left[pr] > 0u) {
            var a = sh_pair_lo[pr];
            var b = sh_pair_hi[pr];
            // The path from the root to node k: the bits of k + 1 after its
            // leading 1 (0: the midpoint had the bracket's signature, a moves;
            // 1: b moves).
            let n = k + 1u;
            let level = 31u - countLeadingZeros(n);
            var ok = true;
            for (var bit = level; bit > 0u; bit--) {
                if (abs(b - a) <= tol) { ok = false; break; }
                let cc = 0.5 * (a + b);
                if (((n >> (bit - 1u)) & 1u) == 0u) { a = cc; } else { b = cc; }
            }
            if (ok && level < sh_pair_left[pr] && abs(b - a) > tol) {
                let cc = 0.5 * (a + b);
                let sp = slips[first + q];
                let yc = map_y(cc).x;
                let lf = solve_line(yc, sp.sx, sp.sy, sp.phi);
                atomicAdd(&sh_used[q], 1u);
                if (lf.ok == 0u) {
                    atomicStore(&sh_ovf[q], 1u);
                }
                res = select(1u, 0u, lf.sig == sh_pair_sig[pr]);
                let f = line_si(yc, lf);
                sh_lines[sl].fx = f.x;
                sh_lines[sl].fy = f.y;
                sh_lines[sl].mz = f.z;
            }
        }
        sh_tree[sl] = res;
    }
}

// The walk of every pair's tree (lane 0, see jump_search): each pair's bracket moved by the
// levels its nodes decided, its ends' lines kept; sh_active the pairs still searching.
fn walk_trees(npts: u32, npairs: u32, per: u32, depth: u32, ends: u32, slots: u32, tol: real) {
    var left = 0u;
    var walked = 0u;
    for (var j = 0u; j < npairs; j++) {
        walked += 1u;
        let pr = sh_plist[j];
        var a = sh_pair_lo[pr];
        var b = sh_pair_hi[pr];
        var k = 0u;
        var it = sh_pair_left[pr];
        let ea = ends + 2u * j;
        for (var level = 0u; level < depth && it > 0u; level++) {
            if (search_done(ea, a, b, tol)) {
                it = 0u;
                break;
            }
            let r = sh_tree[j * per + k];
            if (r > 1u) { atomicStore(&sh_ovf[pr / MAX_NEW], 1u); it = 0u; break; }
            let cc = 0.5 * (a + b);
            // The node's line becomes the end it moved.
            var node = sh_lines[j * per + k];
            node.sig = 1u;
            if (r == 0u) {
                a = cc;
                sh_lines[ea] = node;
                k = 2u * k + 1u;
            } else {
                b = cc;
                sh_lines[ea + 1u] = node;
                k = 2u * k + 2u;
            }
            it -= 1u;
        }
        if (search_done(ea, a, b, tol)) {
            it = 0u;
        } else if (it == 0u) {
            // Its levels spent before it was located: not a result.
            atomicStore(&sh_ovf[pr / MAX_NEW], 1u);
        }
        sh_pair_lo[pr] = a;
        sh_pair_hi[pr] = b;
        sh_pair_left[pr] = it;
        if (it > 0u) { left += 1u; }
    }
    // Every node back to "not evaluated": a lane whose loops llvmpipe ended (its
    // work spent) leaves it so, and the next walk then fails the point instead
    // of reading a stale result.
    var cleared = 0u;
    for (var s = 0u; s < slots; s++) {
        sh_tree[s] = 2u;
        cleared += 1u;
    }
    if (cleared != slots || walked != npairs) {
        for (var q = 0u; q < npts; q++) { atomicStore(&sh_ovf[q], 1u); }
        left = 0u;
    }
    sh_active = left;
}

// A point's new edges from its located pairs, merged into its edges (its lane).
fn pair_edges(q: u32) {
    let np = sh_np[q];
    var ended = 0u;
    for (var i = 0u; i < np; i++) {
        ended += 1u;
        let a = sh_pair_lo[q * MAX_NEW + i];
        let b = sh_pair_hi[q * MAX_NEW + i];
        // A pair still searching when the rounds ended is not located.
        if (sh_pair_left[q * MAX_NEW + i] != 0u) {
            atomicStore(&sh_ovf[q], 1u);
        }
        sh_new[q * MAX_NEW + i] = 0.5 * (a + b);
    }
    if (ended != np) { atomicStore(&sh_ovf[q], 1u); }
    merge_edges(q, np, true);
    sh_splits[q] += np;
    sh_lused[q] += atomicLoad(&sh_used[q]);
}

// ---- the results, each point on its lane.
fn write_result(lid: u32, first: u32, npts: u32, solution: bool) {
    if (!solution) {
        companion_end(lid, first, npts);
    } else if (lid < npts) {
        let q = lid;
        var splits = sh_splits[q];
        if (atomicLoad(&sh_ovf[q]) != 0u || sh_summed[q] != 1u || !canary_alive()
            || atomicLoad(&sh_desync) != 0u) {
            splits = STATUS_UNFINISHED;
        }
        var o = slip_out(sh_tot[q], sh_lused[q], splits);
        if (P.write_edges == 1u && sh_mode[q] == MODE_CLOSED && P.shape != SHAPE_RECTANGLE) {
            // The closed form's companion: half the Gauss nodes.
            o.s_fx = sh_kept[q].x;
            o.s_fy = sh_kept[q].y;
            o.s_mz = sh_kept[q].z;
        }
        // The companions march on the point's edges (a closed form has none: its companions
        // are its own forces).
        if (P.write_edges == 1u && splits != STATUS_UNFINISHED && sh_mode[q] == MODE_MARCH) {
            let n = sh_nedges[q];
            for (var k = 0u; k < n; k++) {
                edges[(first + q) * MAX_EDGES + k] = sh_edges[q * MAX_EDGES + k];
            }
        }
        if (q == 0u) {
            o._pad0 = g_useful;
            o._pad1 = g_capacity;
        }
        outs[first + q] = o;
    }
}
