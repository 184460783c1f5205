//! Traversal kernels of the 8-wide compressed BVH (`obvhs` CWBVH, triangles in BVH order): closest hit and
//! occlusion ("any hit") for one ray, and for packets of up to [`PACKET`] rays that share a direction
//! octant (the samples of one pixel: camera rays from one perspective centre, shadow rays towards the sun).
//!
//! The one-ray loops are obvhs's own (`traverse!`). On x86-64 with AVX2 they are compiled a second time
//! and picked at run time, with the node test done on all eight children in one 8-lane pass (obvhs's SSE
//! test takes two 4-lane passes and a branch per child). The packet loop visits each node once for all its
//! rays: the eight children are tested against the packet's rays in the eight AVX2 lanes, a child is
//! entered when any ray hits it, and each leaf triangle is tested against all eight rays at once (kept for
//! the rays that hit its leaf). Every lane computes exactly the products, sums, minima and maxima of obvhs's
//! scalar node test and of its `RtTriangle::intersect` (with glam's operation order) in the same order, no
//! FMA, so each ray sees the same box and triangle answers as when traced alone: the packet visits a
//! superset of each ray's nodes and finds the same closest distance and occlusion (the tests check this
//! against obvhs's traversal, bit for bit).
use glam::{UVec2, Vec3A};
use obvhs::{
    cwbvh::{CwBvh, node::CwBvhNode},
    ray::{Ray, RayHit},
    rt_triangle::RtTriangle,
};

/// Largest number of rays traced together.
pub const PACKET: usize = 8;

/// Closest hit of one ray (as `CwBvh::ray_traverse`, with the triangles in BVH order).
#[inline]
pub fn closest_hit(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> RayHit {
    #[cfg(target_arch = "x86_64")]
    if avx2::available() {
        // SAFETY: the CPU has every feature the AVX2 kernels are compiled with (checked just above).
        return unsafe { avx2::closest_hit(bvh, tris, ray) };
    }
    closest_hit_generic(bvh, tris, ray)
}

/// True when one ray hits nothing (as `CwBvh::ray_traverse_miss`: stops at the first hit).
#[inline]
pub fn misses_all(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> bool {
    #[cfg(target_arch = "x86_64")]
    if avx2::available() {
        // SAFETY: as in `closest_hit`.
        return unsafe { avx2::misses_all(bvh, tris, ray) };
    }
    misses_all_generic(bvh, tris, ray)
}

/// Closest hits of `rays` (any number; traced in packets of up to [`PACKET`] rays with one direction
/// octant, else one by one): `out[i]` is what [`closest_hit`] returns for `rays[i]`.
pub fn closest_hits(bvh: &CwBvh, tris: &[RtTriangle], rays: &[Ray], out: &mut [RayHit]) {
    for (chunk, hits) in rays.chunks(PACKET).zip(out.chunks_mut(PACKET)) {
        #[cfg(target_arch = "x86_64")]
        if chunk.len() > 1 && avx2::available() && one_octant(chunk) {
            // SAFETY: as in `closest_hit`.
            unsafe { avx2::packet::<false>(bvh, tris, chunk, hits) };
            continue;
        }
        for (r, h) in chunk.iter().zip(hits.iter_mut()) {
            *h = closest_hit(bvh, tris, r);
        }
    }
}

/// Occlusion of `rays` (as [`closest_hits`]): `out[i]` is what [`misses_all`] returns for `rays[i]`.
pub fn all_misses(bvh: &CwBvh, tris: &[RtTriangle], rays: &[Ray], out: &mut [bool]) {
    for (chunk, miss) in rays.chunks(PACKET).zip(out.chunks_mut(PACKET)) {
        #[cfg(target_arch = "x86_64")]
        if chunk.len() > 1 && avx2::available() && one_octant(chunk) {
            let mut hits = [RayHit::none(); PACKET];
            // SAFETY: as in `closest_hit`.
            unsafe { avx2::packet::<true>(bvh, tris, chunk, &mut hits[..chunk.len()]) };
            for (m, h) in miss.iter_mut().zip(&hits) {
                *m = !(h.t < f32::INFINITY);
            }
            continue;
        }
        for (r, m) in chunk.iter().zip(miss.iter_mut()) {
            *m = misses_all(bvh, tris, r);
        }
    }
}

/// obvhs's octant code of a direction (which child order the CWBVH traversal uses).
#[inline]
fn octant_inv4(d: Vec3A) -> u32 {
    (if d.x < 0.0 { 0 } else { 0x0404_0404 })
        | (if d.y < 0.0 { 0 } else { 0x0202_0202 })
        | (if d.z < 0.0 { 0 } else { 0x0101_0101 })
}

/// True when all rays share one direction octant.
fn one_octant(rays: &[Ray]) -> bool {
    let o = octant_inv4(rays[0].direction);
    rays.iter().all(|r| octant_inv4(r.direction) == o)
}

#[inline(always)]
fn closest_hit_generic(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> RayHit {
    closest_hit_with(bvh, tris, ray, |node, r, oct| node.intersect_ray(r, oct))
}

#[inline(always)]
fn misses_all_generic(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> bool {
    misses_all_with(bvh, tris, ray, |node, r, oct| node.intersect_ray(r, oct))
}

/// The closest-hit loop with a given node test (`traverse!` expands it in place).
#[inline(always)]
fn closest_hit_with(
    bvh: &CwBvh,
    tris: &[RtTriangle],
    ray: &Ray,
    node_test: impl Fn(&CwBvhNode, &Ray, u32) -> u32,
) -> RayHit {
    let mut hit = RayHit::none();
    let mut r = *ray;
    let mut state = bvh.new_traversal(ray.direction);
    let mut node;
    obvhs::traverse!(bvh, node, state, node_test(node, &r, state.oct_inv4), {
        let t = tris[state.primitive_id as usize].intersect(&r);
        if t < r.tmax {
            hit.primitive_id = state.primitive_id;
            hit.t = t;
            r.tmax = t;
        }
    });
    hit
}

/// The occlusion loop with a given node test.
#[inline(always)]
fn misses_all_with(
    bvh: &CwBvh,
    tris: &[RtTriangle],
    ray: &Ray,
    node_test: impl Fn(&CwBvhNode, &Ray, u32) -> u32,
) -> bool {
    let mut state = bvh.new_traversal(ray.direction);
    let mut node;
    let mut miss = true;
    'outer: {
        obvhs::traverse!(bvh, node, state, node_test(node, ray, state.oct_inv4), {
            if tris[state.primitive_id as usize].intersect(ray) < ray.tmax {
                miss = false;
                break 'outer;
            }
        });
    }
    miss
}

/// obvhs's node-test epsilon (the smallest entry distance).
const NODE_EPSILON: f32 = 0.0001;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use std::arch::x86_64::*;

    /// True when the CPU runs the kernels of this module.
    #[inline]
    pub(super) fn available() -> bool {
        std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("popcnt")
            && std::arch::is_x86_feature_detected!("lzcnt")
            && std::arch::is_x86_feature_detected!("bmi1")
    }

    /// Eight child planes (quantised bytes) as floats.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn planes(q: &[u8; 8]) -> __m256 {
        // SAFETY: reads exactly the 8 bytes of `q`.
        let v = unsafe { _mm_loadl_epi64(q.as_ptr() as *const __m128i) };
        _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v))
    }

    /// Entry and exit distances of the eight children along one axis, the planes swapped for a negative
    /// direction (obvhs's `tmin = q_min · inv + org`).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn slab(lo: &[u8; 8], hi: &[u8; 8], negative: bool, inv: f32, org: f32) -> (__m256, __m256) {
        let (near, far) = if negative { (hi, lo) } else { (lo, hi) };
        let (inv, org) = (_mm256_set1_ps(inv), _mm256_set1_ps(org));
        (
            _mm256_add_ps(_mm256_mul_ps(planes(near), inv), org),
            _mm256_add_ps(_mm256_mul_ps(planes(far), inv), org),
        )
    }

    /// obvhs's `CwBvhNode::intersect_ray` with all eight children in one pass and no per-child branch.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn node_hits(n: &CwBvhNode, ray: &Ray, oct_inv4: u32) -> u32 {
        let inv = n.compute_extent() * ray.inv_direction;
        let org = (Vec3A::from(n.p) - ray.origin) * ray.inv_direction;
        let d = ray.direction;
        let (nx, fx) = slab(&n.child_min_x, &n.child_max_x, d.x < 0.0, inv.x, org.x);
        let (ny, fy) = slab(&n.child_min_y, &n.child_max_y, d.y < 0.0, inv.y, org.y);
        let (nz, fz) = slab(&n.child_min_z, &n.child_max_z, d.z < 0.0, inv.z, org.z);
        let tmin = _mm256_max_ps(nx, _mm256_max_ps(ny, nz));
        let tmax = _mm256_min_ps(fx, _mm256_min_ps(fy, fz));
        let tmin = _mm256_max_ps(tmin, _mm256_set1_ps(NODE_EPSILON));
        let tmax = _mm256_min_ps(tmax, _mm256_set1_ps(ray.tmax));
        let hit = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LE_OQ>(tmin, tmax));
        let (bits8, index8) = n.get_child_and_index_bits(oct_inv4);
        let bits = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(bits8 as i64));
        let index = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(index8 as i64));
        // OR of (child bits << bit index) over the children hit.
        let m = _mm256_and_si256(_mm256_sllv_epi32(bits, index), hit);
        let x = _mm_or_si128(_mm256_castsi256_si128(m), _mm256_extracti128_si256::<1>(m));
        let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b01_00_11_10>(x));
        let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b10_11_00_01>(x));
        _mm_cvtsi128_si32(x) as u32
    }

    #[target_feature(enable = "avx2,popcnt,lzcnt,bmi1")]
    pub(super) fn closest_hit(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> RayHit {
        // The closure inherits this function's target features, so the node test inlines.
        closest_hit_with(bvh, tris, ray, |n, r, o| node_hits(n, r, o))
    }

    #[target_feature(enable = "avx2,popcnt,lzcnt,bmi1")]
    pub(super) fn misses_all(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> bool {
        misses_all_with(bvh, tris, ray, |n, r, o| node_hits(n, r, o))
    }

    /// A packet's origins, directions and tmin in lanes.
    struct RayLanes {
        o: [__m256; 3],
        d: [__m256; 3],
        tmin: __m256,
    }

    /// obvhs's `RtTriangle::intersect` (Möller–Trumbore) of one triangle against the eight rays, lane by
    /// lane with glam's operation order (cross x = a.y·b.z − b.y·a.z, dot = (x·x′ + y·y′) + z·z′, no FMA):
    /// (distances, mask of the rays hit at tmin ≤ t < `bound`).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn triangle_hits(tri: &RtTriangle, r: &RayLanes, bound: __m256) -> (__m256, u32) {
        let b = |v: Vec3A| {
            [
                _mm256_set1_ps(v.x),
                _mm256_set1_ps(v.y),
                _mm256_set1_ps(v.z),
            ]
        };
        let (v0, e1, e2, ng) = (b(tri.v0), b(tri.e1), b(tri.e2), b(tri.ng));
        let (mul, add, sub) = (_mm256_mul_ps, _mm256_add_ps, _mm256_sub_ps);
        let dot = |a: &[__m256; 3], c: &[__m256; 3]| {
            add(add(mul(a[0], c[0]), mul(a[1], c[1])), mul(a[2], c[2]))
        };
        let d = &r.d;
        let c = [sub(v0[0], r.o[0]), sub(v0[1], r.o[1]), sub(v0[2], r.o[2])];
        let rc = [
            sub(mul(d[1], c[2]), mul(c[1], d[2])),
            sub(mul(d[2], c[0]), mul(c[2], d[0])),
            sub(mul(d[0], c[1]), mul(c[0], d[1])),
        ];
        let one = _mm256_set1_ps(1.0);
        let inv_det = _mm256_div_ps(one, dot(&ng, d));
        let u = mul(dot(&rc, &e2), inv_det);
        let v = mul(dot(&rc, &e1), inv_det);
        let w = sub(sub(one, u), v);
        let t = mul(dot(&ng, &c), inv_det);
        // Valid: no sign bit in u, v, w (−0 included, as obvhs) and inv_det ≠ 0; then tmin ≤ t < bound.
        let negative = _mm256_movemask_ps(_mm256_or_ps(_mm256_or_ps(u, v), w)) as u32;
        let nonzero = _mm256_cmp_ps::<_CMP_NEQ_UQ>(inv_det, _mm256_setzero_ps());
        let inside = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GE_OQ>(t, r.tmin),
            _mm256_cmp_ps::<_CMP_LT_OQ>(t, bound),
        );
        let ok = _mm256_movemask_ps(_mm256_and_ps(nonzero, inside)) as u32;
        (t, ok & !negative)
    }

    /// Packet traversal of 2..=8 rays with one octant. `ANY`: stop each ray at its first hit (its
    /// `hits[i].t` is then finite when occluded); else closest hits.
    #[target_feature(enable = "avx2,popcnt,lzcnt,bmi1")]
    pub(super) fn packet<const ANY: bool>(
        bvh: &CwBvh,
        tris: &[RtTriangle],
        rays: &[Ray],
        hits: &mut [RayHit],
    ) {
        let n = rays.len();
        // The rays in lanes: origin, inverse direction, direction (x, y, z), tmin, tmax. Unused lanes never
        // hit (tmax = −∞).
        let mut soa = [[0.0f32; PACKET]; 11];
        soa[10] = [f32::NEG_INFINITY; PACKET];
        for (i, r) in rays.iter().enumerate() {
            let v = [r.origin, r.inv_direction, r.direction];
            for (k, a) in v.iter().enumerate() {
                soa[3 * k][i] = a.x;
                soa[3 * k + 1][i] = a.y;
                soa[3 * k + 2][i] = a.z;
            }
            soa[9][i] = r.tmin;
            soa[10][i] = r.tmax;
        }
        // SAFETY (all loads below): unaligned loads of 8-float arrays.
        let load = |a: &[f32; PACKET]| unsafe { _mm256_loadu_ps(a.as_ptr()) };
        let (ox, oy, oz) = (load(&soa[0]), load(&soa[1]), load(&soa[2]));
        let (ix, iy, iz) = (load(&soa[3]), load(&soa[4]), load(&soa[5]));
        let rays8 = RayLanes {
            o: [ox, oy, oz],
            d: [load(&soa[6]), load(&soa[7]), load(&soa[8])],
            tmin: load(&soa[9]),
        };
        // The rays' own tmax, against which an occlusion query tests triangles.
        let tmax_any = load(&soa[10]);
        let mut tmax = soa[10];
        for h in hits.iter_mut() {
            *h = RayHit::none();
        }
        let all = (1u32 << n) - 1;
        let mut done = 0u32;
        let d = rays[0].direction;
        let (negx, negy, negz) = (d.x < 0.0, d.y < 0.0, d.z < 0.0);
        let oct = octant_inv4(d);
        let mut stack = [UVec2::ZERO; 64];
        let mut sp = 0usize;
        let mut group = UVec2::new(0, 0x8000_0000);
        let eps = _mm256_set1_ps(NODE_EPSILON);
        loop {
            if group.y & 0xff00_0000 == 0 {
                if sp == 0 {
                    break;
                }
                sp -= 1;
                group = stack[sp];
                continue;
            }
            // The next child node of the group (obvhs's `traverse!` order).
            let hits_imask = group.y;
            let offset = 31 - hits_imask.leading_zeros();
            group.y &= !(1u32 << offset);
            if group.y & 0xff00_0000 != 0 {
                stack[sp] = group;
                sp += 1;
            }
            let slot = (offset - 24) ^ (oct & 0xff);
            let relative = (hits_imask & !(0xffff_ffffu32 << slot)).count_ones();
            let node = &bvh.nodes[(group.x + relative) as usize];

            let e = node.compute_extent();
            let p = Vec3A::from(node.p);
            let (ax, ay, az) = (
                _mm256_mul_ps(_mm256_set1_ps(e.x), ix),
                _mm256_mul_ps(_mm256_set1_ps(e.y), iy),
                _mm256_mul_ps(_mm256_set1_ps(e.z), iz),
            );
            let (bx, by, bz) = (
                _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(p.x), ox), ix),
                _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(p.y), oy), iy),
                _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(p.z), oz), iz),
            );
            let mut tmax_v = load(&tmax);
            let mut inner = 0u32;
            let (bits8, index8) = node.get_child_and_index_bits(oct);
            for c in 0..8 {
                let meta = node.child_meta[c];
                if meta == 0 {
                    continue;
                }
                let pick = |lo: &[u8; 8], hi: &[u8; 8], neg: bool| {
                    let (a, b) = if neg { (hi[c], lo[c]) } else { (lo[c], hi[c]) };
                    (_mm256_set1_ps(a as f32), _mm256_set1_ps(b as f32))
                };
                let (qnx, qfx) = pick(&node.child_min_x, &node.child_max_x, negx);
                let (qny, qfy) = pick(&node.child_min_y, &node.child_max_y, negy);
                let (qnz, qfz) = pick(&node.child_min_z, &node.child_max_z, negz);
                let tnx = _mm256_add_ps(_mm256_mul_ps(qnx, ax), bx);
                let tfx = _mm256_add_ps(_mm256_mul_ps(qfx, ax), bx);
                let tny = _mm256_add_ps(_mm256_mul_ps(qny, ay), by);
                let tfy = _mm256_add_ps(_mm256_mul_ps(qfy, ay), by);
                let tnz = _mm256_add_ps(_mm256_mul_ps(qnz, az), bz);
                let tfz = _mm256_add_ps(_mm256_mul_ps(qfz, az), bz);
                let t0 = _mm256_max_ps(tnx, _mm256_max_ps(tny, tnz));
                let t1 = _mm256_min_ps(tfx, _mm256_min_ps(tfy, tfz));
                let t0 = _mm256_max_ps(t0, eps);
                let t1 = _mm256_min_ps(t1, tmax_v);
                let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, t1)) as u32 & !done;
                if mask == 0 {
                    continue;
                }
                let index = ((index8 >> (8 * c)) & 0xff) as u32;
                if meta & 0x1f >= 24 {
                    // Inner child: its traversal-priority bit.
                    inner |= (((bits8 >> (8 * c)) & 0xff) as u32) << index;
                    continue;
                }
                // Leaf: its triangles against the rays that hit it.
                let first = node.primitive_base_idx + (meta & 0x1f) as u32;
                for id in first..first + (meta & 0xe0).count_ones() {
                    let bound = if ANY { tmax_any } else { load(&tmax) };
                    let (t8, mut m) = triangle_hits(&tris[id as usize], &rays8, bound);
                    m &= mask & !done;
                    let mut t = [0.0f32; PACKET];
                    // SAFETY: stores 8 floats into an 8-float array.
                    unsafe { _mm256_storeu_ps(t.as_mut_ptr(), t8) };
                    while m != 0 {
                        let i = m.trailing_zeros() as usize;
                        m &= m - 1;
                        hits[i].primitive_id = id;
                        hits[i].t = t[i];
                        if ANY {
                            done |= 1 << i;
                            tmax[i] = f32::NEG_INFINITY;
                        } else {
                            tmax[i] = t[i];
                        }
                    }
                }
                if ANY && done == all {
                    return;
                }
                tmax_v = load(&tmax);
            }
            group = UVec2::new(
                node.child_base_idx,
                (inner & 0xff00_0000) | node.imask as u32,
            );
        }
    }
}
