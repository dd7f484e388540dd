//! The batch's object cache: each distinct file is read once per process.
//!
//! Reading and parsing a mesh is most of an entry's time when the entries of a manifest
//! plan the same object with different seeds (a dataset): 60 entries of one YCB mesh
//! resampled to 3000 points spent 14.7 ms each, of which the plan took 1 ms. The cache keeps
//! the parsed file ([`MeshFile`]), keyed by its path, length and modification time, so an
//! edited file is read again; each entry builds its point set from a copy with its own
//! load options (resampling, normals, centre of mass, seed), so the answer is the one a
//! fresh load gives. Built-in objects and merged views are not cached.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use anyhow::Context;
use fcgrasp::geometry::io::{read_mesh, MeshFile};
use fcgrasp::geometry::{from_file, Loaded};

use crate::args::ObjectArgs;

/// The most vertices the cache holds, over all its files (about 100 bytes each with the
/// faces): 20 million, some 2 GB. A file that would pass it empties the cache first; a
/// file larger than the bound alone is read each time.
pub const MAX_CACHED_VERTICES: usize = 20_000_000;

/// What identifies a file's content for the cache.
type Key = (PathBuf, u64, Option<SystemTime>);

/// Parsed files shared by the batch's workers.
#[derive(Debug, Default)]
pub struct MeshCache {
    files: Mutex<HashMap<Key, Arc<MeshFile>>>,
    /// Loads served from the cache, for the tests.
    hits: std::sync::atomic::AtomicUsize,
}

impl MeshCache {
    /// `a.load()`, with the file read from the cache when OBJECT is a file and no
    /// `--view` is given.
    pub fn load(&self, a: &ObjectArgs) -> anyhow::Result<Loaded> {
        let source: fcgrasp::ObjectSource = a.object.parse()?;
        let fcgrasp::ObjectSource::File(path) = &source else {
            return Ok(a.load()?.1);
        };
        if !a.view.is_empty() {
            return Ok(a.load()?.1);
        }
        let file = self
            .file(path)
            .with_context(|| format!("cannot load {source}"))?;
        from_file(MeshFile::clone(&file), &a.load_options())
            .map_err(fcgrasp::Error::from)
            .with_context(|| format!("cannot load {source}"))
    }

    /// The parsed file at `path`, read unless the cache holds it unchanged.
    fn file(&self, path: &Path) -> anyhow::Result<Arc<MeshFile>> {
        // A file that cannot be stat'ed is read (and fails there with the reader's message).
        let meta = std::fs::metadata(path).ok();
        let key: Key = (
            path.to_path_buf(),
            meta.as_ref().map_or(0, |m| m.len()),
            meta.as_ref().and_then(|m| m.modified().ok()),
        );
        let cacheable = meta.is_some();
        if cacheable {
            let files = self.files.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(f) = files.get(&key) {
                self.hits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                return Ok(Arc::clone(f));
            }
        }
        let file = Arc::new(read_mesh(path).map_err(fcgrasp::Error::from)?);
        let size = file.mesh.positions.len();
        if cacheable && size <= MAX_CACHED_VERTICES {
            let mut files = self.files.lock().unwrap_or_else(|e| e.into_inner());
            let held: usize = files.values().map(|f| f.mesh.positions.len()).sum();
            if held + size > MAX_CACHED_VERTICES {
                files.clear();
            }
            // Another version of the same path is stale.
            files.retain(|k, _| k.0 != key.0);
            files.insert(key, Arc::clone(&file));
        }
        Ok(file)
    }

    /// Loads served from the cache so far.
    #[cfg(test)]
    pub fn hits(&self) -> usize {
        self.hits.load(std::sync::atomic::Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Wrap {
        #[command(flatten)]
        object: ObjectArgs,
    }

    fn args(words: &[&str]) -> ObjectArgs {
        Wrap::parse_from(std::iter::once("x").chain(words.iter().copied())).object
    }

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/objects")
            .join(name)
    }

    /// Loads from the cache equal fresh loads, under each entry's own options, and a
    /// file rewritten in place is read again.
    #[test]
    fn cached_loads_equal_fresh_loads_and_follow_edits() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("object.ply");
        std::fs::copy(fixture("airfoil.ply"), &path).unwrap();
        let p = path.to_str().unwrap();
        let cache = MeshCache::default();
        for (i, words) in [
            vec![p, "--resample", "200", "--seed", "3"],
            vec![p, "--resample", "200", "--seed", "4"],
            vec![p, "--com", "points"],
        ]
        .iter()
        .enumerate()
        {
            let a = args(words);
            let cached = cache.load(&a).unwrap();
            let fresh = a.load().unwrap().1;
            assert_eq!(cached.set.positions(), fresh.set.positions(), "{words:?}");
            assert_eq!(cached.set.normals(), fresh.set.normals(), "{words:?}");
            assert_eq!(cached.set.center_of_mass(), fresh.set.center_of_mass());
            assert_eq!(cached.format, fresh.format);
            assert_eq!(cache.hits(), i, "{words:?}");
        }
        // Another object under the same path: read again, not served stale.
        std::fs::copy(fixture("sphere.ply"), &path).unwrap();
        let a = args(&[p]);
        let cached = cache.load(&a).unwrap();
        assert_eq!(cache.hits(), 2, "the edited file came from the cache");
        assert_eq!(cached.set.positions(), a.load().unwrap().1.set.positions());
        // Errors are the fresh load's.
        let missing = args(&[dir.path().join("missing.ply").to_str().unwrap()]);
        let e = cache.load(&missing).unwrap_err();
        assert!(format!("{e:#}").contains("missing.ply"), "{e:#}");
        // Built-in objects are not cached.
        cache.load(&args(&["builtin:sphere"])).unwrap();
        assert_eq!(cache.hits(), 2);
    }
}
