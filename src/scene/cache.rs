//! What building a scene computed before in this process (sweep points and
//! optimizer iterations rebuild the same meshes and Mie tables), by typed key.

use std::sync::{Mutex, OnceLock};

/// At most `CAPACITY` entries per kind; full, it is emptied.
const CAPACITY: usize = 32;

/// A small process-wide table compared by key equality (keys hold floats,
/// which validation has checked finite).
pub(super) struct Cache<K, V> {
    entries: OnceLock<Mutex<Vec<(K, V)>>>,
}

impl<K: PartialEq, V: Clone> Cache<K, V> {
    pub(super) const fn new() -> Self {
        Cache {
            entries: OnceLock::new(),
        }
    }

    pub(super) fn get(&self, key: &K) -> Option<V> {
        let m = self.entries.get_or_init(Default::default).lock().ok()?;
        m.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    }

    pub(super) fn put(&self, key: K, value: V) {
        if let Ok(mut m) = self.entries.get_or_init(Default::default).lock() {
            if m.len() >= CAPACITY {
                m.clear();
            }
            m.push((key, value));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_by_key_and_empties_when_full() {
        static C: Cache<(u32, f64), u32> = Cache::new();
        C.put((1, 0.5), 10);
        assert_eq!(C.get(&(1, 0.5)), Some(10));
        assert_eq!(C.get(&(1, 0.25)), None);
        for i in 0..CAPACITY as u32 {
            C.put((100 + i, 0.0), i);
        }
        assert_eq!(C.get(&(1, 0.5)), None, "emptied when full");
        assert_eq!(C.get(&(131, 0.0)), Some(31));
    }
}
