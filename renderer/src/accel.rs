//! Ray queries against the scene triangles through an 8-wide compressed BVH (`obvhs` CWBVH). Triangles
//! are stored in BVH order so the traversal indexes them directly. The traversal loops are obvhs's own
//! (`traverse!` with its SIMD node test), compiled a second time with AVX2/POPCNT/LZCNT/BMI and picked at
//! run time: the node-slot arithmetic is bit counting, which the x86-64 baseline lacks as instructions.
use crate::dispatch::dispatch;
use crate::mesh::{Mesh, SurfaceKind};
use glam::{DVec3, UVec2, Vec3A};
use obvhs::{
    BvhBuildParams,
    cwbvh::{CwBvh, builder::build_cwbvh_from_tris},
    ray::{Ray, RayHit},
    rt_triangle::RtTriangle,
    triangle::Triangle,
};
use std::time::Duration;

/// A closest-hit result.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    /// Distance along the (unit) ray direction, m.
    pub t: f64,
    /// Hit point, scene frame.
    pub point: DVec3,
    /// Unit geometric normal, turned to face the incoming ray.
    pub normal: DVec3,
    /// Surface kind of the triangle.
    pub kind: SurfaceKind,
}

/// The acceleration structure and the triangles in BVH order.
pub struct Accel {
    bvh: CwBvh,
    tris: Vec<RtTriangle>,
    normals: Vec<DVec3>,
    kinds: Vec<SurfaceKind>,
    /// Scene bounding box (min, max).
    pub bounds: (DVec3, DVec3),
}

impl Accel {
    /// Build the BVH over a mesh with obvhs's `medium_build` (uses the current rayon pool).
    pub fn build(mesh: &Mesh) -> Self {
        Self::build_with(mesh, BvhBuildParams::medium_build())
    }

    /// Build with obvhs's `very_slow_build` (full reinsertion passes): about 3× the build time of
    /// [`Accel::build`] for ~5 % faster traversal, worth it when many rays follow (rendering).
    pub fn build_for_rendering(mesh: &Mesh) -> Self {
        Self::build_with(mesh, BvhBuildParams::very_slow_build())
    }

    /// Build the BVH with the given obvhs build parameters.
    pub fn build_with(mesh: &Mesh, params: BvhBuildParams) -> Self {
        let tris: Vec<Triangle> = mesh
            .triangles
            .iter()
            .map(|t| Triangle {
                v0: mesh.positions[t[0] as usize],
                v1: mesh.positions[t[1] as usize],
                v2: mesh.positions[t[2] as usize],
            })
            .collect();
        let bvh = build_cwbvh_from_tris(&tris, params, &mut Duration::default());
        let order = &bvh.primitive_indices;
        let rt: Vec<RtTriangle> = order
            .iter()
            .map(|&i| RtTriangle::from(&tris[i as usize]))
            .collect();
        let normals = order
            .iter()
            .map(|&i| {
                let t = &tris[i as usize];
                let n = (t.v1 - t.v0).cross(t.v2 - t.v0);
                DVec3::new(n.x as f64, n.y as f64, n.z as f64).normalize_or_zero()
            })
            .collect();
        let kinds = order.iter().map(|&i| mesh.kinds[i as usize]).collect();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in &mesh.positions {
            let p = DVec3::new(p.x as f64, p.y as f64, p.z as f64);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        Self {
            bvh,
            tris: rt,
            normals,
            kinds,
            bounds: (lo, hi),
        }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }
    /// True without triangles.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    fn ray(origin: DVec3, dir: DVec3, tmax: f64) -> Ray {
        Ray::new(
            Vec3A::new(origin.x as f32, origin.y as f32, origin.z as f32),
            Vec3A::new(dir.x as f32, dir.y as f32, dir.z as f32),
            0.0,
            tmax as f32,
        )
    }

    /// Closest hit along origin + t·dir, 0 < t < tmax.
    pub fn closest(&self, origin: DVec3, dir: DVec3, tmax: f64) -> Option<Hit> {
        let ray = Self::ray(origin, dir, tmax);
        let hit = closest_hit(&self.bvh, &self.tris, &ray);
        if !(hit.t < ray.tmax) {
            return None;
        }
        let id = hit.primitive_id as usize;
        let t = hit.t as f64;
        let mut n = self.normals[id];
        if n.dot(dir) > 0.0 {
            n = -n;
        }
        Some(Hit {
            t,
            point: origin + dir * t,
            normal: n,
            kind: self.kinds[id],
        })
    }

    /// True when nothing lies on origin + t·dir for 0 < t < tmax (early-exit traversal).
    pub fn unoccluded(&self, origin: DVec3, dir: DVec3, tmax: f64) -> bool {
        misses_all(&self.bvh, &self.tris, &Self::ray(origin, dir, tmax))
    }
}

dispatch!(closest_hit, closest_hit_generic, ["avx2", "popcnt", "lzcnt", "bmi1"],
    (bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> RayHit);
dispatch!(misses_all, misses_all_generic, ["avx2", "popcnt", "lzcnt", "bmi1"],
    (bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> bool);

/// Closest-hit traversal (as `CwBvh::ray_traverse`, with the triangles in BVH order).
#[inline(always)]
fn closest_hit_generic(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> RayHit {
    let mut hit = RayHit::none();
    let mut r = *ray;
    let mut state = bvh.new_traversal(ray.direction);
    let mut node;
    obvhs::traverse!(bvh, node, state, node.intersect_ray(&r, state.oct_inv4), {
        let t = tris[state.primitive_id as usize].intersect(&r);
        if t < r.tmax {
            hit.primitive_id = state.primitive_id;
            hit.t = t;
            r.tmax = t;
        }
    });
    hit
}

/// Occlusion traversal that stops at the first hit (as `CwBvh::ray_traverse_miss`).
#[inline(always)]
fn misses_all_generic(bvh: &CwBvh, tris: &[RtTriangle], ray: &Ray) -> bool {
    let mut state = bvh.new_traversal(ray.direction);
    let mut node;
    let mut miss = true;
    'outer: {
        obvhs::traverse!(bvh, node, state, node.intersect_ray(ray, state.oct_inv4), {
            if tris[state.primitive_id as usize].intersect(ray) < ray.tmax {
                miss = false;
                break 'outer;
            }
        });
    }
    miss
}

/// Offset a hit point along its normal so secondary rays do not re-hit the same triangle.
pub fn offset_origin(p: DVec3, n: DVec3) -> DVec3 {
    let scale = 1.0 + p.abs().max_element();
    p + n * (2e-5 * scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::HeightField;
    use rand::{RngExt, SeedableRng};

    /// Our dispatched traversal loops against obvhs's own `ray_traverse` / `ray_traverse_miss` on the same
    /// BVH: the same hits (triangle and distance, bit for bit) and the same occlusion answers.
    #[test]
    fn dispatched_traversal_matches_obvhs_reference_traversal() {
        let n = 40;
        let heights = (0..n * n)
            .map(|i| {
                let (x, y) = ((i % n) as f64, (i / n) as f64);
                3.0 * (x / 5.0).sin() * (y / 7.0).cos() + 0.5 * ((x + y) / 1.3).sin()
            })
            .collect();
        let dem = HeightField {
            nx: n,
            ny: n,
            gsd_m: 1.0,
            heights_m: heights,
        };
        let accel = Accel::build_for_rendering(&Mesh::terrain(&dem, -5.0));
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let (mut hits, mut blocked) = (0, 0);
        for _ in 0..4000 {
            let o = DVec3::new(
                rng.random_range(-22.0..22.0),
                rng.random_range(-22.0..22.0),
                rng.random_range(0.0..12.0),
            );
            let d = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let ray = Accel::ray(o, d, f64::INFINITY);
            let tris = &accel.tris;
            let mut want = RayHit::none();
            let want_hit = accel
                .bvh
                .ray_traverse(ray, &mut want, |r, id| tris[id].intersect(r));
            let got = closest_hit(&accel.bvh, tris, &ray);
            assert_eq!(got.t < ray.tmax, want_hit);
            if want_hit {
                hits += 1;
                assert_eq!(got.t.to_bits(), want.t.to_bits());
                assert_eq!(got.primitive_id, want.primitive_id);
            }
            let want_miss = accel
                .bvh
                .ray_traverse_miss(ray, |r, id| tris[id].intersect(r));
            assert_eq!(accel.unoccluded(o, d, f64::INFINITY), want_miss);
            assert_eq!(misses_all_generic(&accel.bvh, tris, &ray), want_miss);
            blocked += usize::from(!want_miss);
        }
        assert!(
            hits > 1000 && blocked > 1000,
            "{hits} hits, {blocked} blocked"
        );
    }
}
