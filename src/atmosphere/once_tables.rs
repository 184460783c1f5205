//! Process-wide optics tables (6S aerosol phase moments, droplet Mie at the radius nodes) are built once,
//! inside `OnceLock` initialisers. [`par_map`] spreads such a build over plain scoped threads instead of
//! the rayon pool: a rayon worker waiting inside an initialiser may steal a job that re-enters the same
//! `OnceLock` (the model's own parallel loop over wavelengths), which deadlocks; plain threads never steal.
use std::thread;

/// `items.iter().map(f).collect()`, computed on up to `available_parallelism` scoped threads, in order.
pub fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(items.len())
        .max(1);
    if threads == 1 {
        return items.iter().map(f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    let f = &f;
    thread::scope(|s| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|c| s.spawn(move || c.iter().map(f).collect::<Vec<R>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| match h.join() {
                Ok(v) => v,
                Err(p) => std::panic::resume_unwind(p),
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn keeps_order() {
        let v: Vec<usize> = (0..37).collect();
        assert_eq!(
            super::par_map(&v, |x| x * x),
            v.iter().map(|x| x * x).collect::<Vec<_>>()
        );
        assert!(super::par_map(&[] as &[usize], |x| *x).is_empty());
    }
}
