// bristle steady shader, stage workgroup: the workgroup state shared by the phases: the pool of lines, the pairs of the zone-change search, the sums; the lane-work counters; the cost key that orders the pool.
// CPU twin: src/steady/patch.rs (the line placement).
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

// ---------------------------------------------------------------- workgroup phases

// A workgroup solves PTS slip points (PTS and the pool size MAX_LINES come from the host,
// chosen from the adapter's workgroup memory). Their lines share one pool: each pass lays
// out the lines of as many points as the pool holds (a wave), orders them by an estimate of
// their cost (the sliding length of the line's mean slip) so that lanes running in lock step
// get lines of similar work, marches them, and then each point's own lane (lane q for the
// point q) scans, merges and sums that point's lines in their y order, as one workgroup
// per point did. The zone-change searches of all the points run together on all lanes.

struct LineRec {
    v: real,
    w: real,
    fx: real,
    fy: real,
    mz: real,
    adh: real,
    sig: u32,
    lead: u32,
}

const PTS: u32 = PTS_HOST;
const MAX_PAIRS: u32 = PTS * MAX_NEW;
const TREE: u32 = MAX_PAIRS + WG;
const MODE_OFF: u32 = 0u;
const MODE_CLOSED: u32 = 1u;
const MODE_MARCH: u32 = 2u;

// Per point q: its edges at q * MAX_EDGES, its new edges at q * MAX_NEW, its pairs at
// q * MAX_NEW.
var<workgroup> sh_mode: array<u32, PTS>;
var<workgroup> sh_edges: array<real, PTS * MAX_EDGES>;
var<workgroup> sh_nedges: array<u32, PTS>;
var<workgroup> sh_new: array<real, PTS * MAX_NEW>;
var<workgroup> sh_nnew: array<atomic<u32>, PTS>;
var<workgroup> sh_le: array<real, MAX_LE>;
// The pool and the current wave: each point's first slot and line count (0: not in it).
var<workgroup> sh_lines: array<LineRec, MAX_LINES>;
// The order of the wave's marches: (cost key << 16) | (0xffff - slot), sorted descending
// (a bitonic sort over KEYS, the power of two >= MAX_LINES; 0 pads).
var<workgroup> sh_key: array<u32, KEYS_HOST>;
var<workgroup> sh_off: array<u32, PTS>;
var<workgroup> sh_cnt: array<u32, PTS>;
var<workgroup> sh_total: u32;
var<workgroup> sh_wave_lo: u32;
// The wave's points lo..hi (the next wave starts at hi).
var<workgroup> sh_wave_hi: u32;
// The slots laid out and the sort's compare-exchanges: fewer when a loop was cut short,
// and then every point of the wave fails.
var<workgroup> sh_laid: atomic<u32>;
// Set when a loop with barriers inside ended early on some lanes (llvmpipe's cap on an
// invocation's loop iterations ends the loop it falls in): the lanes no longer meet at the
// same barriers, and every point of the workgroup goes to the CPU.
var<workgroup> sh_desync: atomic<u32>;
var<workgroup> sh_stages: u32;
// The searches: each point's pairs, the list of all of them, bisection steps left per pair
// (0: done), pairs still searching, each tree node's result (0 same signature, 1 different,
// 2 not evaluated).
var<workgroup> sh_pair_lo: array<real, MAX_PAIRS>;
var<workgroup> sh_pair_hi: array<real, MAX_PAIRS>;
var<workgroup> sh_pair_sig: array<u32, MAX_PAIRS>;
var<workgroup> sh_pair_left: array<u32, MAX_PAIRS>;
var<workgroup> sh_np: array<u32, PTS>;
var<workgroup> sh_plist: array<u32, MAX_PAIRS>;
var<workgroup> sh_npairs: u32;
var<workgroup> sh_active: u32;
var<workgroup> sh_tree: array<u32, TREE>;
// Per point: splits, lines solved, search lines, the sums, whether they are final.
var<workgroup> sh_splits: array<u32, PTS>;
var<workgroup> sh_lused: array<u32, PTS>;
var<workgroup> sh_used: array<atomic<u32>, PTS>;
var<workgroup> sh_tot: array<vec4<real>, PTS>;
// Per point with zone changes: the pieces of its edges the second pass solves again (a bit
// per piece, 64 pieces >= MAX_EDGES - 1), and the first pass's sum over the others.
var<workgroup> sh_fmask: array<vec2<u32>, PTS>;
var<workgroup> sh_kept: array<vec4<real>, PTS>;
var<workgroup> sh_summed: array<u32, PTS>;
// Set when a workgroup array was too small for a slip point or one of its loops was cut
// short: the host then solves the point on the CPU instead (so that GPU and CPU always answer
// the same problem).
var<workgroup> sh_ovf: array<atomic<u32>, PTS>;
// Lines of the point marched to their end in the current wave (see solve_line's `done`).
var<workgroup> sh_done: array<atomic<u32>, PTS>;
var<workgroup> sh_work_sum: atomic<u32>;
// The counting build: the busiest lane's units in each round of the current phase.
const ROUNDS: u32 = 48u;
var<workgroup> sh_round: array<atomic<u32>, ROUNDS>;

// The counting build, after a lane's work in round `round` of a phase (a round: one
// iteration of a loop the lanes run in lock step, reconverging after it).
fn count_line(round: u32) {
    if (!COUNTING) { return; }
    atomicMax(&sh_round[min(round, ROUNDS - 1u)], g_work);
    atomicAdd(&sh_work_sum, g_work);
    g_work = 0u;
}

// The end of a phase of the counting build (in uniform control flow): lane 0 adds the
// phase's useful units and its lock-step capacity, the lanes times the busiest lane's units
// summed over the rounds.
fn count_phase(lid: u32) {
    if (!COUNTING) { return; }
    workgroupBarrier();
    if (lid == 0u) {
        g_useful += atomicLoad(&sh_work_sum);
        atomicStore(&sh_work_sum, 0u);
        for (var r = 0u; r < ROUNDS; r++) {
            g_capacity += WG * atomicLoad(&sh_round[r]);
            atomicStore(&sh_round[r], 0u);
        }
    }
    workgroupBarrier();
}

fn leading_margin(y: real, sx: real, sy: real, phi: real) -> real {
    let x0 = x0_of(y);
    let lx = sx + phi * y;
    let ly = sy - phi * x0;
    let kx = P.kx / P.p0;
    let ky = P.ky / P.p0;
    return len_r(vec2<real>(kx * lx, ky * ly)) * x0 - 2.0 * P.mu0;
}

// The ordering key of a line at v of a point: the sliding length, in u = x/x0 from the
// leading edge, of a line with the mean |K lambda| of this one ((11.58)-(11.60) with a
// parabolic pressure), quantized. Lines that slide longer take more sliding steps.
fn cost_key(v: real, sx: real, sy: real, phi: real) -> u32 {
    let y = map_y(v).x;
    let x0 = x0_of(y);
    let lx = sx + phi * y;
    let ph = phi * x0;
    let kx = P.kx * x0 / P.p0;
    let ky = P.ky * x0 / P.p0;
    let d = sqrt(kx * kx * lx * lx + ky * ky * (sy * sy + ph * ph / 3.0)) / P.mu0;
    return u32(clamp(d, 0.0, 2.0) * 512.0);
}

// Insert the point q's new edges sh_new[q, 0..n) into its sorted edges, drop near-duplicates
// (the point's lane only). With `track` (the search's edges), sh_fmask[q] is carried from
// the old pieces to the new: a new piece is solved again where the old piece that holds it
// was marked, and every unmarked old piece must come through unchanged (its lines are in
// sh_kept[q]), else the point fails.
