// bristle steady shader, stage march: the passes of a workgroup: march the pool of lines, the closed-form points, the companions of the error estimate.
// CPU twin: src/steady/patch.rs (marched_patch, the estimate's companions).
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

fn march_pass(lid: u32, first: u32, npts: u32, which: u32) {
    if (lid == 0u) { sh_wave_hi = 0u; }
    var finished = false;
    loop {
        // Lane 0 lays out the wave: the next points in order while their lines fit (one
        // loop over every point, counted).
        if (lid == 0u) {
            let lo = sh_wave_hi;
            var hi = lo;
            var acc = 0u;
            var full = false;
            var seen = 0u;
            for (var q = 0u; q < PTS; q++) {
                seen += 1u;
                sh_cnt[q] = 0u;
                if (q < lo || q >= npts || full) { continue; }
                var need = sh_mode[q] == MODE_MARCH && atomicLoad(&sh_ovf[q]) == 0u;
                if (which == 2u && sh_np[q] == 0u) { need = false; }
                if (need) {
                    var n = (sh_nedges[q] - 1u) * P.nodes;
                    if (which == 2u) {
                        let m = sh_fmask[q];
                        n = (countOneBits(m.x) + countOneBits(m.y)) * P.nodes;
                    }
                    if (n > MAX_LINES) {
                        atomicStore(&sh_ovf[q], 1u);
                    } else if (acc + n > MAX_LINES) {
                        full = true;
                        continue;
                    } else {
                        sh_off[q] = acc;
                        sh_cnt[q] = n;
                        acc += n;
                    }
                }
                hi = q + 1u;
            }
            if (seen != PTS) {
                atomicStore(&sh_desync, 1u);
                hi = npts;
                acc = 0u;
            }
            sh_total = acc;
            sh_wave_lo = lo;
            sh_wave_hi = hi;
            atomicStore(&sh_laid, 0u);
        }
        let wlo = workgroupUniformLoad(&sh_wave_lo);
        if (wlo >= npts) {
            finished = true;
            break;
        }
        let whi = workgroupUniformLoad(&sh_wave_hi);
        let total = workgroupUniformLoad(&sh_total);
        // Each slot's line (v, w) and its cost key.
        let nodes = P.nodes;
        for (var s = lid; s < total; s += WG) {
            let q = point_of(s, wlo, whi);
            if (q >= PTS) { continue; }
            let sl = slips[first + q];
            let i = s - sh_off[q];
            let eb = q * MAX_EDGES;
            // Passes 1 and 3: every piece; the second: the pieces of sh_fmask[q].
            var piece = i / nodes;
            if (which == 2u) {
                piece = nth_piece(sh_fmask[q], i / nodes);
                if (piece + 1u >= sh_nedges[q]) { continue; }
            }
            let a = sh_edges[eb + piece];
            let b = sh_edges[eb + piece + 1u];
            let g = gl[i % nodes];
            let v = 0.5 * (a + b) + 0.5 * (b - a) * g.x;
            sh_lines[s].v = v;
            sh_lines[s].w = 0.5 * (b - a) * g.y;
            sh_key[s] = (cost_key(v, sl.sx, sl.sy, sl.phi) << 16u) | (0xffffu - s);
            atomicAdd(&sh_laid, 1u);
        }
        // The order: by key, costliest first, ties by slot (a bitonic sort, every
        // compare-exchange counted).
        // n2: the power of two >= total; its sort has s (s + 1) / 2 stages, s = log2(n2).
        var n2 = 1u;
        if (total > 1u) { n2 = 1u << (32u - countLeadingZeros(total - 1u)); }
        let lg = 31u - countLeadingZeros(n2);
        var stages = 0u;
        for (var s = total + lid; s < n2; s += WG) { sh_key[s] = 0u; }
        workgroupBarrier();
        var swaps = 0u;
        for (var k = 2u; k <= n2; k *= 2u) {
            for (var j = k / 2u; j > 0u; j /= 2u) {
                stages += 1u;
                for (var i = lid; i < n2 / 2u; i += WG) {
                    swaps += 1u;
                    // The pair (a, a + j) of this stage: a has bit j clear.
                    let a = (i / j) * 2u * j + i % j;
                    let b = a + j;
                    let ka = sh_key[a];
                    let kb = sh_key[b];
                    // Descending in blocks of k whose bit k is clear, ascending in the others.
                    let desc = (a & k) == 0u;
                    if ((ka < kb) == desc) {
                        sh_key[a] = kb;
                        sh_key[b] = ka;
                    }
                }
                workgroupBarrier();
            }
        }
        atomicAdd(&sh_laid, swaps);
        if (stages != lg * (lg + 1u) / 2u) { atomicStore(&sh_desync, 1u); }
        if (lid == 0u) { sh_stages = stages * (n2 / 2u); }
        workgroupBarrier();
        // The marches, in that order.
        for (var r = lid; r < total; r += WG) {
            let s = 0xffffu - (sh_key[r] & 0xffffu);
            let q = point_of(s, wlo, whi);
            if (q >= PTS) {
                count_line((r - lid) / WG);
                continue;
            }
            let sl = slips[first + q];
            sh_lines[s] = line_at(q, sh_lines[s].v, sh_lines[s].w, sl.sx, sl.sy, sl.phi);
            count_line((r - lid) / WG);
        }
        count_phase(lid);
        workgroupBarrier();
        // Each point of the wave on its lane: checked, scanned (pass 1), summed.
        if (lid >= wlo && lid < whi && sh_cnt[lid] > 0u) {
            let q = lid;
            if (atomicLoad(&sh_done[q]) != sh_cnt[q]
                || atomicLoad(&sh_laid) != total + sh_stages) {
                atomicStore(&sh_ovf[q], 1u);
            }
            atomicStore(&sh_done[q], 0u);
            sh_lused[q] += sh_cnt[q];
            if (which == 1u) {
                scan_pairs(q);
                if (sh_np[q] == 0u) { reduce_point(q, 1u); }
            } else if (which == 2u) {
                reduce_point(q, 2u);
            } else {
                sh_tot[q] = sum_lines(q, false);
                sh_summed[q] = 1u;
            }
        }
        workgroupBarrier();
    }
    if (!finished) { atomicStore(&sh_desync, 1u); }
}

// The closed form per line of an isotropic phi = 0 point (no marching; the point's lane).
fn closed_point(q: u32, sl: SlipIn) {
    let sx = sl.sx;
    let sy = sl.sy;
    let sigma = len_r(vec2<real>(sx, sy));
    var ux: real = 0.0;
    var uy: real = 0.0;
    if (sigma > 0.0) { ux = sx / sigma; uy = sy / sigma; }
    if (P.shape == SHAPE_RECTANGLE) {
        let t = closed_line(sigma, P.a);
        let w = 2.0 * P.b;
        sh_tot[q] = vec4<real>(-ux * t.x * w, -uy * t.x * w, -uy * t.y * w, t.z * w);
        sh_lused[q] = 1u;
        sh_splits[q] = 0u;
        sh_summed[q] = 1u;
        return;
    }
    // tau in [0, pi/2], doubled; split where lines start to slide at the leading edge.
    var e1 = PI_2;
    var np = 1u;
    var splits = 0u;
    if (sigma > 0.0) {
        let x0c = 2.0 * P.mu0 * P.p0 / (P.kx * sigma);
        if (x0c > 0.0 && x0c < P.a) {
            let r = x0c / P.a;
            var ys: real = 0.0;
            if (P.shape == SHAPE_ELLIPSE) {
                ys = P.b * sqrt((1.0 - r) * (1.0 + r));
            } else {
                ys = P.b * pow_r(1.0 - pow_r(r, P.n_exp), 1.0 / P.n_exp);
            }
            let v = asin_r(clamp(ys / P.b, -1.0, 1.0));
            if (v > 0.0 && v < PI_2) { e1 = v; np = 2u; splits = 2u; }
        }
    }
    // The cf_nodes rule; with the estimate, also the rule of half as many nodes after it in
    // gl (the CPU's companion of the closed form, to sh_kept).
    var want = np * P.cf_nodes;
    var summed = 0u;
    for (var rule = 0u; rule < 1u + P.write_edges; rule++) {
        var n = P.cf_nodes;
        var g0 = P.nodes;
        if (rule == 1u) {
            n = P.cf_nodes / 2u;
            g0 = P.nodes + P.cf_nodes;
            want += np * n;
        }
        let total = np * n;
        var s = vec4<real>(0.0);
        var comp = vec4<real>(0.0);
        for (var i = 0u; i < total; i++) {
            summed += 1u;
            let pnl = i / n;
            let k = i % n;
            var lo: real = 0.0;
            var hi = e1;
            if (pnl == 1u) { lo = e1; hi = PI_2; }
            let g = gl[g0 + k];
            let half = 0.5 * (hi - lo);
            let t = 0.5 * (lo + hi) + half * g.x;
            let cl = closed_line(sigma, x0_of(P.b * sin_r(t)));
            let w = 2.0 * half * g.y * P.b * cos_r(t);
            let term = vec4<real>(-ux * cl.x, -uy * cl.x, -uy * cl.y, cl.z) * w - comp;
            let tt = s + term;
            comp = (tt - s) - term;
            s = tt;
        }
        if (rule == 0u) { sh_tot[q] = s; } else { sh_kept[q] = s; }
    }
    sh_lused[q] = want;
    sh_splits[q] = splits;
    if (summed == want) { sh_summed[q] = 1u; } else { atomicStore(&sh_ovf[q], 1u); }
}

// The point q's workgroup state before a dispatch's work (its lane).
fn reset_point(q: u32) {
    sh_mode[q] = MODE_OFF;
    atomicStore(&sh_ovf[q], 0u);
    atomicStore(&sh_done[q], 0u);
    atomicStore(&sh_used[q], 0u);
    atomicStore(&sh_nnew[q], 0u);
    sh_np[q] = 0u;
    sh_lused[q] = 0u;
    sh_splits[q] = 0u;
    sh_summed[q] = 0u;
    sh_cnt[q] = 0u;
    sh_tot[q] = vec4<real>(0.0);
}

// A companion dispatch of the error estimate (P.mode 1: the solution's lines at P.steps, the
// march companion's; 2: the lines companion's pieces, see companion_edges), on the edges the
// solution wrote: no leading-edge switches, spin centre or search of its own (as the CPU's
// companions). It adds its lines to the solution's record and its forces to s_* (mode 1) or
// l_* (mode 2); a point it cannot finish becomes unfinished (to the CPU). Closed forms and
// points the solution did not finish are left as they are. The start, each point on its lane:
// its state and edges.
fn companion_start(lid: u32, first: u32, npts: u32) {
    let hi = map_hi();
    if (lid < PTS) {
        let q = lid;
        if (q < npts) {
            g_base = outs[first + q];
            let sl = slips[first + q];
            if (g_base.splits != STATUS_UNFINISHED && !(sl.phi == 0.0 && P.iso == 1u)) {
                sh_mode[q] = MODE_MARCH;
                var o = g_base;
                o.splits = STATUS_UNFINISHED;
                outs[first + q] = o;
                // The edges run up to map_hi().
                var n = 0u;
                for (var k = 0u; k < MAX_EDGES; k++) {
                    let e = edges[(first + q) * MAX_EDGES + k];
                    sh_edges[q * MAX_EDGES + k] = e;
                    if (e == hi) {
                        n = k + 1u;
                        break;
                    }
                }
                sh_nedges[q] = n;
                if (n < 2u) { atomicStore(&sh_ovf[q], 1u); }
                if (P.mode == 2u && n >= 2u) { companion_edges(q); }
            }
        }
    }
}

// The end of a companion dispatch, each point on its lane (after its pass over the pieces).
fn companion_end(lid: u32, first: u32, npts: u32) {
    if (lid < npts && sh_mode[lid] == MODE_MARCH) {
        let q = lid;
        if (atomicLoad(&sh_ovf[q]) == 0u && sh_summed[q] == 1u && canary_alive()
            && atomicLoad(&sh_desync) == 0u) {
            var o = g_base;
            o.lines += sh_lused[q];
            let t = sh_tot[q];
            if (P.mode == 1u) {
                o.s_fx = t.x;
                o.s_fy = t.y;
                o.s_mz = t.z;
            } else {
                o.l_fx = t.x;
                o.l_fy = t.y;
                o.l_mz = t.z;
            }
            outs[first + q] = o;
        }
    }
}
