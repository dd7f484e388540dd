//! The batch's object cache: each distinct file is read once per process, and each point
//! set built once per set of load options.
//!
//! Reading and parsing a mesh is most of an entry's time when the entries of a manifest
//! plan the same object with different seeds (a dataset): 60 entries of one YCB mesh
//! resampled to 3000 points spent 14.7 ms each, of which the plan took 1 ms. The cache keeps
//! the parsed file ([`PreparedMesh`]: the file with the checks that depend on its mesh
//! alone, done once), keyed by its path, length and modification time, so an edited file is
//! read again; an entry whose load options (resampling and its seed,
//! normals, neighbours, centre of mass) differ from every earlier one builds its point set
//! from a copy, and one whose options match an earlier entry's takes that point set, so the
//! answer is the one a fresh load gives. Built-in objects and merged views are not cached.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use anyhow::Context;
use fcgrasp::geometry::io::read_mesh;
use fcgrasp::geometry::{LoadOptions, Loaded, PointSet, PreparedMesh};

use crate::args::ObjectArgs;

/// The most vertices the cache holds, over all its files (about 100 bytes each with the
/// faces): 20 million, some 2 GB. A file that would pass it empties the cache first; a
/// file larger than the bound alone is read each time.
pub const MAX_CACHED_VERTICES: usize = 20_000_000;

/// The most point sets the cache holds, over all files and options; the oldest goes first.
pub const MAX_CACHED_SETS: usize = 64;

/// What identifies a file's content for the cache.
type Key = (PathBuf, u64, Option<SystemTime>);

/// A point set built from a cached file with some load options.
#[derive(Debug, Clone)]
pub struct Built {
    /// The point set.
    pub set: PointSet,
    /// Whether the mesh it came from is closed.
    pub closed: bool,
}

/// Parsed files and built point sets shared by the batch's workers.
#[derive(Debug, Default)]
pub struct MeshCache {
    files: Mutex<HashMap<Key, Arc<PreparedMesh>>>,
    sets: Mutex<Vec<(Key, LoadOptions, Built)>>,
    /// Point sets served from the cache so far, for the tests.
    set_hits: std::sync::atomic::AtomicUsize,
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
        file.load(&a.load_options())
            .map_err(fcgrasp::Error::from)
            .with_context(|| format!("cannot load {source}"))
    }

    /// The point set of `a.load()` (and whether its mesh is closed): from the cache when
    /// an earlier load of the same unchanged file had the same load options, else built
    /// (through [`load`](Self::load)) and kept.
    pub fn point_set(&self, a: &ObjectArgs) -> anyhow::Result<Built> {
        let source: fcgrasp::ObjectSource = a.object.parse()?;
        let key = match &source {
            fcgrasp::ObjectSource::File(path) if a.view.is_empty() => file_key(path),
            _ => None,
        };
        let Some(key) = key else {
            let loaded = self.load(a)?;
            return Ok(Built {
                set: loaded.set,
                closed: loaded.closed,
            });
        };
        let options = a.load_options();
        {
            let sets = self.sets.lock().unwrap_or_else(|e| e.into_inner());
            if let Some((_, _, b)) = sets.iter().find(|(k, o, _)| *k == key && *o == options) {
                self.set_hits
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                return Ok(b.clone());
            }
        }
        let loaded = self.load(a)?;
        let built = Built {
            set: loaded.set,
            closed: loaded.closed,
        };
        let mut sets = self.sets.lock().unwrap_or_else(|e| e.into_inner());
        // Sets of an older version of the file are stale.
        sets.retain(|(k, _, _)| k.0 != key.0 || *k == key);
        let mut held: usize = sets.iter().map(|(_, _, b)| b.set.len()).sum();
        while !sets.is_empty()
            && (sets.len() >= MAX_CACHED_SETS || held + built.set.len() > MAX_CACHED_VERTICES)
        {
            held -= sets.remove(0).2.set.len();
        }
        if built.set.len() <= MAX_CACHED_VERTICES {
            sets.push((key, options, built.clone()));
        }
        Ok(built)
    }

    /// The parsed file at `path`, read unless the cache holds it unchanged.
    fn file(&self, path: &Path) -> anyhow::Result<Arc<PreparedMesh>> {
        // A file that cannot be stat'ed is read (and fails there with the reader's message).
        let key = file_key(path);
        let cacheable = key.is_some();
        let key = key.unwrap_or_else(|| (path.to_path_buf(), 0, None));
        if cacheable {
            let files = self.files.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(f) = files.get(&key) {
                self.hits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                return Ok(Arc::clone(f));
            }
        }
        let file = Arc::new(PreparedMesh::new(
            read_mesh(path).map_err(fcgrasp::Error::from)?,
        ));
        let size = file.file().mesh.positions.len();
        if cacheable && size <= MAX_CACHED_VERTICES {
            let mut files = self.files.lock().unwrap_or_else(|e| e.into_inner());
            let held: usize = files.values().map(|f| f.file().mesh.positions.len()).sum();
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

/// The cache key of the file at `path`; `None` when it cannot be stat'ed (it is then read,
/// and fails there with the reader's message).
fn file_key(path: &Path) -> Option<Key> {
    let meta = std::fs::metadata(path).ok()?;
    Some((path.to_path_buf(), meta.len(), meta.modified().ok()))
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

    /// A point set is built once per file and load options: entries that differ only in
    /// their search seed share it once `--resample-seed` fixes the sample, and each set
    /// equals a fresh load's.
    #[test]
    fn point_sets_are_shared_by_entries_with_the_same_load_options() {
        let path = fixture("airfoil.ply");
        let p = path.to_str().unwrap();
        let cache = MeshCache::default();
        let set_hits = || cache.set_hits.load(std::sync::atomic::Ordering::Relaxed);
        let runs: [(&[&str], usize); 5] = [
            (&["--resample", "200", "--seed", "1"], 0),
            // The seed seeds the sample too: a new set.
            (&["--resample", "200", "--seed", "2"], 0),
            (
                &["--resample", "200", "--seed", "3", "--resample-seed", "1"],
                1,
            ),
            (
                &["--resample", "200", "--seed", "4", "--resample-seed", "1"],
                2,
            ),
            (
                &[
                    "--resample",
                    "200",
                    "--seed",
                    "4",
                    "--resample-seed",
                    "1",
                    "--com",
                    "points",
                ],
                2,
            ),
        ];
        for (flags, hits) in runs {
            let words: Vec<&str> = std::iter::once(p).chain(flags.iter().copied()).collect();
            let a = args(&words);
            let built = cache.point_set(&a).unwrap();
            let fresh = a.load().unwrap().1;
            assert_eq!(built.set.positions(), fresh.set.positions(), "{flags:?}");
            assert_eq!(built.set.normals(), fresh.set.normals(), "{flags:?}");
            assert_eq!(built.set.center_of_mass(), fresh.set.center_of_mass());
            assert_eq!(built.closed, fresh.closed);
            assert_eq!(set_hits(), hits, "{flags:?}");
        }
        // Without --resample, --resample-seed is refused (it would do nothing).
        let w = Wrap::try_parse_from(["x", p, "--resample-seed", "1"]);
        assert!(w.is_err());
    }
}
