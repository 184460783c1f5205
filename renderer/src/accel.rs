//! Ray queries against the scene triangles through an 8-wide compressed BVH (`obvhs` CWBVH). Triangles
//! are stored in BVH order so the traversal indexes them directly. The traversal kernels (one ray, or a
//! packet of coherent rays) are in `traversal`.
use crate::mesh::{Mesh, SurfaceKind};
use crate::traversal::{PACKET, all_misses, closest_hit, closest_hits, misses_all};
use glam::{DVec3, Vec3A};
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

    /// The traversal ray. Zero direction components get a reciprocal of ±1e25 instead of obvhs's ±1/ε
    /// (`Ray::new`): with 1/ε the box test treats an axis-parallel ray (an orthographic nadir ray) as if
    /// tilted by ε = 1.2e-7 and misses boxes whose side it passes within about t·ε (5e-5 m at t = 400 m) —
    /// and the triangles inside, which the exact triangle test hits. 1e25 makes that band far smaller than
    /// f32 coordinates resolve while all slab products stay finite (no 0·∞). Other rays are as obvhs
    /// builds them.
    fn ray(origin: DVec3, dir: DVec3, tmax: f64) -> Ray {
        let d = Vec3A::new(dir.x as f32, dir.y as f32, dir.z as f32);
        let mut ray = Ray::new(
            Vec3A::new(origin.x as f32, origin.y as f32, origin.z as f32),
            d,
            0.0,
            tmax as f32,
        );
        let exact = |c: f32, inv: f32| if c == 0.0 { 1e25 } else { inv };
        ray.inv_direction = Vec3A::new(
            exact(d.x, ray.inv_direction.x),
            exact(d.y, ray.inv_direction.y),
            exact(d.z, ray.inv_direction.z),
        );
        ray
    }

    /// Closest hit along origin + t·dir, 0 < t < tmax.
    pub fn closest(&self, origin: DVec3, dir: DVec3, tmax: f64) -> Option<Hit> {
        let ray = Self::ray(origin, dir, tmax);
        self.hit_record(origin, dir, &ray, closest_hit(&self.bvh, &self.tris, &ray))
    }

    /// True when nothing lies on origin + t·dir for 0 < t < tmax (early-exit traversal).
    pub fn unoccluded(&self, origin: DVec3, dir: DVec3, tmax: f64) -> bool {
        misses_all(&self.bvh, &self.tris, &Self::ray(origin, dir, tmax))
    }

    /// [`Accel::closest`] for many (origin, unit direction) pairs with t < ∞, traced in packets of
    /// coherent rays (same answers as one by one): `out` is cleared and gets one entry per ray.
    pub fn closest_many(&self, rays: &[(DVec3, DVec3)], out: &mut Vec<Option<Hit>>) {
        out.clear();
        for chunk in rays.chunks(PACKET) {
            let (r, n) = Self::packet(chunk);
            let mut hits = [RayHit::none(); PACKET];
            closest_hits(&self.bvh, &self.tris, &r[..n], &mut hits[..n]);
            out.extend(
                chunk
                    .iter()
                    .zip(r.iter().zip(&hits))
                    .map(|(&(o, d), (ray, h))| self.hit_record(o, d, ray, *h)),
            );
        }
    }

    /// [`Accel::unoccluded`] for many (origin, unit direction) pairs with t < ∞, traced in packets:
    /// `out` is cleared and gets one entry per ray.
    pub fn unoccluded_many(&self, rays: &[(DVec3, DVec3)], out: &mut Vec<bool>) {
        out.clear();
        for chunk in rays.chunks(PACKET) {
            let (r, n) = Self::packet(chunk);
            let mut free = [false; PACKET];
            all_misses(&self.bvh, &self.tris, &r[..n], &mut free[..n]);
            out.extend_from_slice(&free[..n]);
        }
    }

    /// Up to [`PACKET`] traversal rays with t < ∞ (and how many).
    fn packet(chunk: &[(DVec3, DVec3)]) -> ([Ray; PACKET], usize) {
        let mut r = [Ray::new_inf(Vec3A::ZERO, Vec3A::Z); PACKET];
        for (x, &(o, d)) in r.iter_mut().zip(chunk) {
            *x = Self::ray(o, d, f64::INFINITY);
        }
        (r, chunk.len())
    }

    /// The hit record of a traversal result (None for a miss).
    fn hit_record(&self, origin: DVec3, dir: DVec3, ray: &Ray, hit: RayHit) -> Option<Hit> {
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

    /// A ray from a random point above the rolling terrain's box in a random direction.
    fn random_ray(rng: &mut rand_xoshiro::Xoshiro256PlusPlus) -> (DVec3, DVec3) {
        let o = DVec3::new(
            rng.random_range(-22.0..22.0),
            rng.random_range(-22.0..22.0),
            rng.random_range(0.0..12.0),
        );
        let d = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        (o, d.normalize())
    }

    /// obvhs's own one-ray traversal of (o, d): the ray, whether it hits, and the closest hit.
    fn reference_hit(accel: &Accel, o: DVec3, d: DVec3) -> (Ray, bool, RayHit) {
        let ray = Accel::ray(o, d, f64::INFINITY);
        let tris = &accel.tris;
        let mut want = RayHit::none();
        let hit = accel
            .bvh
            .ray_traverse(ray, &mut want, |r, id| tris[id].intersect(r));
        (ray, hit, want)
    }

    /// A 40 × 40 m rolling terrain, 1-m samples, 1.5–8.5 m high.
    fn rolling_terrain() -> Accel {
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
        Accel::build_for_rendering(&Mesh::terrain(&dem, -5.0))
    }

    /// Our dispatched traversal loops against obvhs's own `ray_traverse` / `ray_traverse_miss` on the same
    /// BVH: the same hits (triangle and distance, bit for bit) and the same occlusion answers.
    #[test]
    fn dispatched_traversal_matches_obvhs_reference_traversal() {
        let accel = rolling_terrain();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let (mut hits, mut blocked) = (0, 0);
        for _ in 0..4000 {
            let (o, d) = random_ray(&mut rng);
            let (ray, want_hit, want) = reference_hit(&accel, o, d);
            let tris = &accel.tris;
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
            assert_eq!(misses_all(&accel.bvh, tris, &ray), want_miss);
            blocked += usize::from(!want_miss);
        }
        assert!(
            hits > 1000 && blocked > 1000,
            "{hits} hits, {blocked} blocked"
        );
    }

    /// The packet kernels against obvhs's own one-ray traversal: coherent camera packets from one
    /// perspective centre, shadow packets towards a high and a low sun from neighbouring surface points (many
    /// occluded), and incoherent chunks with mixed octants. Each ray gets the reference's closest distance
    /// bit for bit and its occlusion answer.
    #[test]
    fn packet_traversal_matches_obvhs_one_ray_traversal() {
        let accel = rolling_terrain();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
        let check = |rays: &[(DVec3, DVec3)]| -> (usize, usize, usize) {
            let (mut got, mut free) = (Vec::new(), Vec::new());
            accel.closest_many(rays, &mut got);
            accel.unoccluded_many(rays, &mut free);
            let (mut hits, mut same_id, mut blocked) = (0, 0, 0);
            for (k, &(o, d)) in rays.iter().enumerate() {
                let (ray, want_hit, want) = reference_hit(&accel, o, d);
                let tris = &accel.tris;
                assert_eq!(got[k].is_some(), want_hit, "ray {k}");
                let one = closest_hit(&accel.bvh, tris, &ray);
                assert_eq!(one.t.to_bits(), want.t.to_bits(), "one ray {k}: {o} {d}");
                if let Some(h) = got[k] {
                    hits += 1;
                    assert_eq!((h.t as f32).to_bits(), want.t.to_bits(), "ray {k}");
                    same_id += usize::from(
                        h.kind == accel.kinds[want.primitive_id as usize]
                            && h.normal
                                .dot(accel.normals[want.primitive_id as usize])
                                .abs()
                                > 1.0 - 1e-12,
                    );
                }
                let want_miss = accel
                    .bvh
                    .ray_traverse_miss(ray, |r, id| tris[id].intersect(r));
                assert_eq!(free[k], want_miss, "ray {k}");
                blocked += usize::from(!want_miss);
            }
            (hits, same_id, blocked)
        };
        // Camera packets: 8 rays through one 1-m footprint each, from 60 m above.
        let eye = DVec3::new(0.0, 0.0, 60.0);
        let mut camera = Vec::new();
        for _ in 0..300 {
            let (cx, cy) = (rng.random_range(-19.0..19.0), rng.random_range(-19.0..19.0));
            for _ in 0..8 {
                let g = DVec3::new(cx + rng.random::<f64>(), cy + rng.random::<f64>(), 0.0);
                camera.push((eye, (g - eye).normalize()));
            }
        }
        let (hits, same, _) = check(&camera);
        assert!(
            hits > 2000 && same + 2 >= hits,
            "{hits} hits, {same} on the same triangle"
        );
        // Orthographic packets: parallel nadir rays (zero x and y direction components).
        let ortho: Vec<(DVec3, DVec3)> = (0..2400)
            .map(|_| {
                let o = DVec3::new(
                    rng.random_range(-19.0..19.0),
                    rng.random_range(-19.0..19.0),
                    30.0,
                );
                (o, DVec3::NEG_Z)
            })
            .collect();
        let (hits, same, _) = check(&ortho);
        assert!(
            hits == ortho.len() && same + 2 >= hits,
            "{hits} hits, {same} on the same triangle"
        );
        // Nadir rays from 400 m passing within 1e-4 m of the grid lines (where the sample-centred cells
        // and the leaf boxes have their sides) hit the terrain, at the brute-force closest distance.
        let near_lines: Vec<(DVec3, DVec3)> = (0..400)
            .map(|k| {
                let x = (k % 37) as f64 - 18.5 + rng.random_range(-1e-4..1e-4);
                let y = rng.random_range(-19.0..19.0);
                (DVec3::new(x, y, 400.0), DVec3::NEG_Z)
            })
            .collect();
        let mut got = Vec::new();
        accel.closest_many(&near_lines, &mut got);
        for (k, &(o, d)) in near_lines.iter().enumerate() {
            let ray = Accel::ray(o, d, f64::INFINITY);
            let brute = accel
                .tris
                .iter()
                .map(|t| t.intersect(&ray))
                .fold(f32::INFINITY, f32::min);
            let one = accel.closest(o, d, f64::INFINITY).map(|h| h.t as f32);
            assert_eq!(one, Some(brute), "one ray {k}: {o}");
            assert_eq!(
                got[k].map(|h| h.t as f32),
                Some(brute),
                "packet ray {k}: {o}"
            );
        }
        let mut points = Vec::new();
        accel.closest_many(&camera, &mut points);
        for zenith_deg in [30.0f64, 80.0] {
            let sun = crate::sky::direction_from_angles(zenith_deg, 120.0);
            let frame = crate::sampling::Frame::from_normal(sun);
            let shadow: Vec<(DVec3, DVec3)> = points
                .iter()
                .flatten()
                .map(|h| {
                    let jitter = crate::sampling::uniform_cone(rng.random(), rng.random(), 0.99999);
                    (offset_origin(h.point, h.normal), frame.to_world(jitter))
                })
                .collect();
            let (_, _, blocked) = check(&shadow);
            if zenith_deg > 45.0 {
                assert!(
                    blocked > 200 && blocked + 200 < shadow.len(),
                    "{blocked} blocked"
                );
            }
        }
        let random: Vec<(DVec3, DVec3)> = (0..2000).map(|_| random_ray(&mut rng)).collect();
        let (hits, _, blocked) = check(&random);
        assert!(
            hits > 500 && blocked > 500,
            "{hits} hits, {blocked} blocked"
        );
    }
}
