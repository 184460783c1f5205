//! Deferred band work for paths over library materials with Lambertian BRDFs. On such a path the throughput
//! is a scalar times the product of the reflectance spectra met so far, T(λ) = c · Π ρ_m(λ), and every
//! emitter term it collects is a scalar times that product times the emitter's spectrum (the sun, the
//! outside ground, a sky cell). Instead of one pass over the bands per vertex, the integrator books each term
//! as (material multiset, emitter, scalar) in the pixel's ledger, and the ledger expands every distinct
//! (multiset, emitter) once per pixel: the same sums in another order. The products are built once per
//! multiset and kept. A sky dome with one spectrum in every cell (isotropic) is booked as a scalar too;
//! otherwise each multiset keeps a band vector Σ w·L_cell. Paths reaching a glossy vertex or a texel
//! reflectance (a reflectance cube) continue with the band-vector throughput (`integrator`).
use crate::scene::Scene;
use std::collections::HashMap;

/// A multiset of up to four library materials (sorted ids + 1, 16 bits each; 0 = empty slot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Key(u64);

impl Key {
    /// The empty multiset (T = c).
    pub const EMPTY: Key = Key(0);

    /// Number of materials.
    pub fn len(self) -> usize {
        (0..4)
            .filter(|i| (self.0 >> (16 * i)) & 0xffff != 0)
            .count()
    }

    /// True for the empty multiset.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The multiset with material `id` added; None when full or the id does not fit.
    pub fn with(self, id: u32) -> Option<Key> {
        if id >= 0xffff || self.len() == 4 {
            return None;
        }
        let mut ids: Vec<u64> = self.slots().collect();
        ids.push(id as u64 + 1);
        ids.sort_unstable();
        Some(Key(ids
            .iter()
            .enumerate()
            .fold(0, |k, (i, &s)| k | (s << (16 * i)))))
    }

    /// The material ids, ascending.
    fn slots(self) -> impl Iterator<Item = u64> {
        (0..4)
            .map(move |i| (self.0 >> (16 * i)) & 0xffff)
            .filter(|&s| s != 0)
    }

    /// The multiset without its largest id, and that id.
    fn split_last(self) -> (Key, u32) {
        let n = self.len();
        let last = (self.0 >> (16 * (n - 1))) & 0xffff;
        (Key(self.0 & !(0xffff << (16 * (n - 1)))), (last - 1) as u32)
    }
}

/// An emitter whose light a path collects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Emitter {
    Sun,
    Sky(usize),
    Outside,
}

/// One (multiset, emitter) sum of a pixel.
#[derive(Debug, Clone)]
struct Entry {
    key: Key,
    /// Scalar weights of the sun, the (uniform) sky and the outside ground.
    w: [f64; 3],
    /// Offset of its Σ w·L_cell band vector in `sky_sums` (non-uniform domes).
    sky: Option<usize>,
}

/// The per-pixel ledger with the per-thread cache of reflectance products.
pub struct Ledger {
    bands: usize,
    /// Every cell of the dome has the same spectrum.
    sky_uniform: bool,
    entries: Vec<Entry>,
    sky_sums: Vec<f64>,
    /// Product spectra Π ρ_m by multiset, and their maxima (for Russian roulette).
    index: HashMap<Key, usize>,
    products: Vec<f64>,
    maxima: Vec<f64>,
}

impl Ledger {
    /// An empty ledger for `scene`.
    pub fn new(scene: &Scene) -> Self {
        Self {
            bands: scene.bands,
            sky_uniform: scene.sky.is_uniform(),
            entries: Vec::new(),
            sky_sums: Vec::new(),
            index: HashMap::new(),
            products: Vec::new(),
            maxima: Vec::new(),
        }
    }

    /// Offset of the product spectrum of `key` (≠ EMPTY) in `products`, built on first use.
    fn product(&mut self, scene: &Scene, key: Key) -> usize {
        if let Some(&i) = self.index.get(&key) {
            return i;
        }
        let (rest, id) = key.split_last();
        let rho = &scene.surfaces.materials[id as usize].reflectance;
        let start = if rest.is_empty() {
            self.products.extend_from_slice(rho);
            self.products.len() - self.bands
        } else {
            let r = self.product(scene, rest);
            let start = self.products.len();
            self.products.extend_from_within(r..r + self.bands);
            crate::spectrum::mul_assign(&mut self.products[start..], rho);
            start
        };
        let m = crate::spectrum::max(&self.products[start..]);
        self.index.insert(key, start);
        self.maxima.push(m);
        start
    }

    /// max_λ Π ρ_m(λ) of `key` (1 for the empty multiset).
    pub fn max_product(&mut self, scene: &Scene, key: Key) -> f64 {
        if key.is_empty() {
            return 1.0;
        }
        let i = self.product(scene, key);
        self.maxima[i / self.bands]
    }

    /// Write c · Π ρ_m(λ) of `key` into `t`.
    pub fn expand(&mut self, scene: &Scene, key: Key, c: f64, t: &mut [f64]) {
        if key.is_empty() {
            t.fill(c);
        } else {
            let i = self.product(scene, key);
            for (x, &p) in t.iter_mut().zip(&self.products[i..i + self.bands]) {
                *x = c * p;
            }
        }
    }

    /// Book w · Π ρ_m(λ) · E(λ) for the multiset `key` and emitter `e`.
    pub fn add(&mut self, scene: &Scene, key: Key, e: Emitter, w: f64) {
        let k = match self.entries.iter().position(|x| x.key == key) {
            Some(k) => k,
            None => {
                self.entries.push(Entry {
                    key,
                    w: [0.0; 3],
                    sky: None,
                });
                self.entries.len() - 1
            }
        };
        match e {
            Emitter::Sun => self.entries[k].w[0] += w,
            Emitter::Outside => self.entries[k].w[2] += w,
            Emitter::Sky(_) if self.sky_uniform => self.entries[k].w[1] += w,
            Emitter::Sky(cell) => {
                let off = *self.entries[k].sky.get_or_insert_with(|| {
                    self.sky_sums.resize(self.sky_sums.len() + self.bands, 0.0);
                    self.sky_sums.len() - self.bands
                });
                crate::spectrum::add_scaled(
                    &mut self.sky_sums[off..off + self.bands],
                    w,
                    scene.sky.radiance(cell),
                );
            }
        }
    }

    /// Add every booked sum to `acc` and empty the ledger.
    pub fn flush(&mut self, scene: &Scene, acc: &mut [f64]) {
        let nb = self.bands;
        let entries = std::mem::take(&mut self.entries);
        for e in &entries {
            let p = self.product(scene, e.key);
            let (sun, sky, out) = (
                &scene.sun.irradiance_normal,
                scene.sky.radiance(0),
                &scene.outside_radiance,
            );
            let [ws, wk, wo] = e.w;
            let prod = &self.products[p..p + nb];
            let terms = acc.iter_mut().zip(prod).zip(sun.iter().zip(out));
            match e.sky {
                None => {
                    for (((a, &p), (&s, &o)), &k) in terms.zip(sky) {
                        *a += p * (ws * s + wk * k + wo * o);
                    }
                }
                Some(off) => {
                    for (((a, &p), (&s, &o)), &k) in terms.zip(&self.sky_sums[off..off + nb]) {
                        *a += p * (ws * s + wo * o + k);
                    }
                }
            }
        }
        self.entries = entries;
        self.entries.clear();
        self.sky_sums.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_multisets() {
        let a = Key::EMPTY.with(3).unwrap().with(1).unwrap();
        let b = Key::EMPTY.with(1).unwrap().with(3).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 2);
        assert_eq!(a.split_last(), (Key::EMPTY.with(1).unwrap(), 3));
        let full = a.with(0).unwrap().with(7).unwrap();
        assert_eq!(full.len(), 4);
        assert!(full.with(2).is_none());
        assert!(Key::EMPTY.with(0xffff).is_none());
    }
}
