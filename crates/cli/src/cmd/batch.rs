//! `fcgrasp batch`: many plans from a JSON Lines manifest, resumable, shardable.
//!
//! Each manifest line is a JSON object whose fields are `plan`'s flags in snake_case
//! (`object` is the OBJECT argument): `{"object": "builtin:sphere", "friction": 0.5,
//! "local_optimal": true}` runs `fcgrasp plan builtin:sphere --friction 0.5
//! --local-optimal`. A `true` field is a switch, `false` and `null` leave it out, an array
//! is comma-joined. The entry is parsed by exactly the parser of `plan`, so it accepts the
//! same values and gives the same errors.

use std::collections::HashMap;
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use clap::Parser;
use serde_json::{Map, Value};

use fcgrasp::geometry::io::read_file_bounded;

use crate::cmd::plan;
use crate::exit::{self, bad};

mod cache;

pub use cache::MeshCache;

/// The help's examples.
pub const EXAMPLES: &str = "Examples:\n  \
    fcgrasp batch manifest.jsonl --out results.jsonl\n  \
    fcgrasp batch manifest.jsonl --out results.3.jsonl --shard 3/16 --jobs 2\n\n\
    A manifest line: {\"object\": \"builtin:sphere\", \"friction\": 0.5, \"seed\": 3, \
    \"time_limit\": 10}\n\
    A result line:   {\"entry\": 1, \"object\": \"builtin:sphere\", \"plan\": {...}} or \
    {\"entry\": 1, \"object\": ..., \"error\": \"...\"}\n\
    Rerunning with the same --out skips the entries already there.";

/// `fcgrasp batch MANIFEST --out RESULTS`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The manifest: one JSON object per line (blank lines and lines starting with # are
    /// skipped); entries are numbered by their line.
    #[arg(value_name = "MANIFEST.jsonl")]
    pub manifest: PathBuf,

    /// The results file, appended to one whole line per entry.
    #[arg(long, value_name = "RESULTS.jsonl")]
    pub out: PathBuf,

    /// Run only shard K of N (K from 0 to N-1): the entries whose position among the
    /// manifest's entries, counted from 0, is K modulo N.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,

    /// Entries planned at the same time.
    #[arg(long, value_name = "J", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1024), allow_negative_numbers = true)]
    pub jobs: u64,

    /// No summary line on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let err = || format!("expected K/N with 0 <= K < N, got {s:?}");
    let (k, n) = s.split_once('/').ok_or_else(err)?;
    let k: usize = k.trim().parse().map_err(|_| err())?;
    let n: usize = n.trim().parse().map_err(|_| err())?;
    if n == 0 || k >= n {
        return Err(err());
    }
    Ok((k, n))
}

/// `plan`'s parser, for one manifest entry.
#[derive(Debug, Parser)]
#[command(name = "entry", no_binary_name = true, disable_help_flag = true)]
struct EntryArgs {
    #[command(flatten)]
    plan: plan::Args,
}

/// One manifest entry: its line, its text, its JSON (or why the line is not an object),
/// and the hash of its normalised content.
#[derive(Debug, Clone)]
pub struct Entry {
    line: usize,
    text: String,
    value: Result<Map<String, Value>, String>,
    key: String,
}

/// The content key of a manifest line: FNV-1a (64 bits, hex) of the entry's JSON with its
/// fields sorted and no white space (so reordering fields or spacing changes nothing), or
/// of the trimmed line when it is not JSON. A result line carries its entry's key as
/// `input_hash`; a rerun plans again an entry whose line changed since.
fn content_key(value: &Result<Map<String, Value>, String>, line: &str) -> String {
    let text = match value {
        Ok(m) => serde_json::to_string(m).unwrap_or_else(|_| line.trim().to_owned()),
        Err(_) => line.trim().to_owned(),
    };
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl Entry {
    /// The entry of manifest line `line` (counted from 1) whose text is `text`.
    pub fn parse(line: usize, text: &str) -> Entry {
        let value = match serde_json::from_str::<Value>(text) {
            Ok(Value::Object(m)) => Ok(m),
            Ok(_) => Err("the line is not a JSON object".into()),
            Err(e) => Err(format!("the line is not JSON: {e}")),
        };
        let key = content_key(&value, text);
        Entry {
            line,
            text: text.to_owned(),
            value,
            key,
        }
    }

    /// Its manifest line, counted from 1.
    pub fn line(&self) -> usize {
        self.line
    }

    /// The manifest line's text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Its result line, without the newline: `{"entry": LINE, "object": ..., "input_hash":
    /// ..., "plan": {...}}`, or `"error": "..."` in place of the plan. Files are read through
    /// `cache`.
    pub fn result_line(&self, cache: &MeshCache) -> Result<String, String> {
        let head = format!(
            "{{\"entry\":{},\"object\":{},\"input_hash\":\"{}\"",
            self.line,
            self.object(),
            self.key
        );
        match plan_entry(self, cache) {
            Ok(p) => Ok(format!("{head},\"plan\":{p}}}")),
            Err(e) => Err(format!("{head},\"error\":{}}}", Value::String(e))),
        }
    }

    fn object(&self) -> Value {
        match &self.value {
            Ok(m) => m.get("object").cloned().unwrap_or(Value::Null),
            Err(_) => Value::Null,
        }
    }
}

/// The command-line words of an entry: OBJECT first, then `--flag value` per field.
fn entry_words(m: &Map<String, Value>) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    match m.get("object") {
        Some(Value::String(o)) => words.push(o.clone()),
        Some(_) => return Err("\"object\" must be a string".into()),
        None => return Err("the entry has no \"object\"".into()),
    }
    for key in m.keys() {
        // Output options of `plan`: a batch writes its results to --out only, so these
        // are refused rather than silently ignored.
        if matches!(key.as_str(), "json" | "quiet" | "plot" | "html") {
            return Err(format!(
                "{key:?} is not a plan setting in a manifest (a batch writes only its --out file)"
            ));
        }
    }
    words.extend(flag_words(m.iter().filter(|(k, _)| *k != "object"))?);
    Ok(words)
}

/// Settings as command-line flags, one `--flag=value` per field, its name in snake_case
/// (`time_limit` is `--time-limit`): a `true` field is a switch, `false` and `null` leave
/// it out, an array is comma-joined, and an object is refused. Manifest entries and the
/// Python package's keyword arguments become flags by this rule.
pub fn flag_words<'a>(
    fields: impl IntoIterator<Item = (&'a String, &'a Value)>,
) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    for (key, value) in fields {
        let flag = format!("--{}", key.replace('_', "-"));
        match value {
            Value::Null | Value::Bool(false) => {}
            Value::Bool(true) => words.push(flag),
            Value::Number(n) => words.push(format!("{flag}={n}")),
            Value::String(s) => words.push(format!("{flag}={s}")),
            Value::Array(items) => {
                let parts: Result<Vec<String>, String> = items
                    .iter()
                    .map(|v| match v {
                        Value::String(s) => Ok(s.clone()),
                        Value::Number(n) => Ok(n.to_string()),
                        _ => Err(format!("{key:?}: array items must be strings or numbers")),
                    })
                    .collect();
                words.push(format!("{flag}={}", parts?.join(",")));
            }
            Value::Object(_) => return Err(format!("{key:?}: objects are not settings")),
        }
    }
    Ok(words)
}

/// A clap error on one line, without its `error: ` prefix and its usage and help hints:
/// how a manifest entry's or a keyword argument's bad setting is reported
/// (`the following required arguments were not provided: --friction <MU>`).
pub fn usage_message(e: &clap::Error) -> String {
    let text = e.to_string();
    let parts: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
        .collect();
    let line = parts.join(" ");
    let line = line.trim_start_matches("error: ");
    if line.is_empty() {
        "invalid settings".to_owned()
    } else {
        line.to_owned()
    }
}

/// Plans one entry: the plan's JSON (fields in `plan --json`'s order), or the error as
/// one line.
fn plan_entry(entry: &Entry, cache: &MeshCache) -> Result<String, String> {
    let m = entry.value.as_ref().map_err(Clone::clone)?;
    let words = entry_words(m)?;
    let args = EntryArgs::try_parse_from(words).map_err(|e| usage_message(&e))?;
    let a = args.plan;
    let run = || -> anyhow::Result<String> {
        // A hand's collision checks need the object's solid: such entries load the object
        // themselves (the cache keeps point sets only).
        let (set, solid) = if a.hand.hand.is_some() && !a.hand.options.no_collisions {
            let (source, loaded) = a.object.load()?;
            let solid = plan::collision_solid(&a.hand, &source, &loaded, a.object.seed)?;
            (loaded.set, solid)
        } else {
            (cache.point_set(&a.object)?.set, None)
        };
        // SIGINT ends the search too, even without a time limit (three SIGINTs were
        // ignored by an entry with `"time_limit": 0`); such a result is not written.
        let p = plan::planner(&a, set)?
            .collision_solid(solid)
            .cancel(Some(&INTERRUPTED))
            .plan()?;
        Ok(serde_json::to_string(&p)?)
    };
    run().map_err(|e| exit::one_line(&e))
}

/// The largest manifest read: 256 MiB (millions of entries); an endless stream is refused
/// once this many bytes were read.
pub const MAX_MANIFEST_BYTES: u64 = 256 << 20;

/// The largest results file read when resuming: 1 GiB (about half a million plans with
/// their traces). A larger one is refused before anything is written.
pub const MAX_RESULTS_BYTES: u64 = 1 << 30;

/// Reads the manifest's entries.
fn read_manifest(path: &Path) -> anyhow::Result<Vec<Entry>> {
    let bytes = read_file_bounded(path, MAX_MANIFEST_BYTES)
        .map_err(|e| bad(format!("cannot read the manifest {}: {e}", path.display())))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        bad(format!(
            "cannot read the manifest {}: not UTF-8 text: {e}",
            path.display()
        ))
    })?;
    Ok(text
        .lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim();
            !t.is_empty() && !t.starts_with('#')
        })
        .map(|(i, l)| Entry::parse(i + 1, l))
        .collect())
}

/// The entries already in the results file, after cutting off a last line that an
/// interruption left unfinished. Nothing is cut unless every complete line is a result line
/// of `fcgrasp batch` and the unfinished one starts like one: a file that is not a results
/// file is refused as it is.
///
/// Returns, per entry line, the `input_hash` of each of its result lines (`None` for lines
/// written before results carried one, which count as done, as they did).
fn done_entries(path: &Path) -> anyhow::Result<HashMap<usize, Vec<Option<String>>>> {
    let mut done: HashMap<usize, Vec<Option<String>>> = HashMap::new();
    let bytes = match read_file_bounded(path, MAX_RESULTS_BYTES) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(done),
        Err(e) => return Err(bad(format!("cannot read {}: {e}", path.display()))),
    };
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let text = String::from_utf8_lossy(&bytes[..complete]);
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let parsed = serde_json::from_str::<Value>(line).ok();
        let entry = parsed
            .as_ref()
            .and_then(|v| v.get("entry").and_then(Value::as_u64));
        match entry {
            Some(e) => {
                let hash = parsed
                    .as_ref()
                    .and_then(|v| v.get("input_hash").and_then(Value::as_str))
                    .map(str::to_owned);
                done.entry(e as usize).or_default().push(hash);
            }
            None => {
                return Err(bad(format!(
                    "{} line {}: not a result line of fcgrasp batch (refusing to append to it)",
                    path.display(),
                    i + 1
                )))
            }
        }
    }
    if complete < bytes.len() {
        let tail = &bytes[complete..];
        if !tail.starts_with(b"{\"entry\":") {
            return Err(bad(format!(
                "{}: its last line is not a result line of fcgrasp batch (refusing to change it)",
                path.display()
            )));
        }
        let f = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| bad(format!("cannot repair {}: {e}", path.display())))?;
        f.set_len(complete as u64)
            .map_err(|e| bad(format!("cannot repair {}: {e}", path.display())))?;
    }
    Ok(done)
}

/// Set by the SIGINT handler: workers finish their current entry and take no new one.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The exit code after SIGINT (128 + SIGINT's number, as shells report it).
const EXIT_INTERRUPTED: u8 = 130;

/// A batch's state once it has started: the manifest's entries, the results file (open
/// for appending and locked against a second writer) and the entries of the shard that are
/// not done yet. `fcgrasp batch` and the Python package's Ray runner both run through it,
/// so they select, resume and write alike.
#[derive(Debug)]
pub struct Session {
    out_path: PathBuf,
    out: Mutex<std::fs::File>,
    entries: usize,
    shard: usize,
    todo: Vec<Entry>,
    stale: usize,
}

impl Session {
    /// Reads the manifest, opens and locks `out`, cuts an unfinished last line, and finds
    /// the entries of shard `K/N` (all without one) that have no result line for their
    /// content yet. Bad input (a missing manifest, `out` being the manifest or not a regular
    /// file, another writer) is an error found before anything is written.
    pub fn open(
        manifest: &Path,
        out: &Path,
        shard: Option<(usize, usize)>,
    ) -> anyhow::Result<Self> {
        if same_file::is_same_file(manifest, out).unwrap_or(false) {
            return Err(bad(format!(
                "--out {} is the manifest: results go to a file of their own",
                out.display()
            )));
        }
        // A device or pipe is no results file: `/dev/full` reads endless zeros (23 GB were
        // read into memory before the run was killed).
        if let Ok(m) = std::fs::metadata(out) {
            if !m.is_file() {
                return Err(bad(format!(
                    "--out {} is not a regular file (results are appended to a file and resumed from it)",
                    out.display()
                )));
            }
        }
        let entries = read_manifest(manifest)?;
        // One writer per results file: an advisory lock, held until this run ends (two runs
        // on one --out wrote every entry twice).
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(out)
            .map_err(|e| bad(format!("cannot open {}: {e}", out.display())))?;
        match fs4::FileExt::try_lock(&file) {
            Ok(()) => {}
            Err(fs4::TryLockError::WouldBlock) => {
                return Err(bad(format!(
                "{} is being written by another fcgrasp batch; wait for it, or use another --out",
                out.display()
            )))
            }
            Err(fs4::TryLockError::Error(e)) => {
                return Err(bad(format!("cannot lock {}: {e}", out.display())))
            }
        }
        let done = done_entries(out)?;
        let total = entries.len();
        let shard: Vec<Entry> = entries
            .into_iter()
            .enumerate()
            .filter(|(i, _)| shard.is_none_or(|(k, n)| i % n == k))
            .map(|(_, e)| e)
            .collect();
        // Done: a result line for the entry's line with its content (or from before results
        // carried one). Stale: result lines for the line, all for other content (the
        // manifest was edited): planned again, and the new line is appended after the stale
        // ones.
        let is_done = |e: &Entry| {
            done.get(&e.line)
                .is_some_and(|hs| hs.iter().any(|h| h.as_ref().is_none_or(|h| *h == e.key)))
        };
        let stale = shard
            .iter()
            .filter(|e| done.contains_key(&e.line) && !is_done(e))
            .count();
        let shard_len = shard.len();
        let todo: Vec<Entry> = shard.into_iter().filter(|e| !is_done(e)).collect();
        Ok(Session {
            out_path: out.to_path_buf(),
            out: Mutex::new(file),
            entries: total,
            shard: shard_len,
            todo,
            stale,
        })
    }

    /// The entries still to plan, in manifest order.
    pub fn todo(&self) -> &[Entry] {
        &self.todo
    }

    /// The manifest's entries, over all shards.
    pub fn entries(&self) -> usize {
        self.entries
    }

    /// The entries of this shard.
    pub fn shard_entries(&self) -> usize {
        self.shard
    }

    /// Entries of this shard whose result lines are all for other content (the manifest
    /// changed since): they are in [`todo`](Self::todo).
    pub fn stale(&self) -> usize {
        self.stale
    }

    /// The message about [`stale`](Self::stale) entries, when there are any.
    pub fn stale_message(&self) -> Option<String> {
        (self.stale > 0).then(|| {
            format!(
                "{} entries changed since their results were written: they are planned again, \
                 and their new result lines follow the stale ones in {} (read the last line of an entry)",
                self.stale,
                self.out_path.display()
            )
        })
    }

    /// Appends one result line (a newline is added) and flushes it, whole. A failed write
    /// (a full disk, a closed device) is bad output, exit 2.
    pub fn write(&self, line: &str) -> anyhow::Result<()> {
        let mut text = String::with_capacity(line.len() + 1);
        text.push_str(line);
        text.push('\n');
        let mut f = self.out.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(text.as_bytes())
            .and_then(|()| f.flush())
            .map_err(|e| bad(format!("cannot write {}: {e}", self.out_path.display())))
    }
}

/// Runs the subcommand.
///
/// SIGINT (Ctrl-C) stops the run: the searches in progress end at their next check (every
/// move, start and node, with or without a time limit) and their entries are not written,
/// every result line already written is whole, so a rerun with the same arguments resumes
/// where it stopped.
pub fn run(a: &Args) -> anyhow::Result<ExitCode> {
    // A second handler cannot be installed in one process; that only matters in tests.
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    let session = Session::open(&a.manifest, &a.out, a.shard)?;
    if let Some(m) = session.stale_message() {
        // Said even with --quiet: the results file holds lines that no longer match.
        eprintln!("{m}");
    }
    let todo = session.todo();
    let cache = MeshCache::default();
    let next = AtomicUsize::new(0);
    let (ok, failed) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let write_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let worker = || loop {
        if INTERRUPTED.load(Ordering::SeqCst) {
            break;
        }
        let i = next.fetch_add(1, Ordering::SeqCst);
        let Some(entry) = todo.get(i) else { break };
        let planned = entry.result_line(&cache);
        if INTERRUPTED.load(Ordering::SeqCst) {
            // Cut short by the signal: the entry is left for the rerun.
            break;
        }
        let line = match planned {
            Ok(line) => {
                ok.fetch_add(1, Ordering::SeqCst);
                line
            }
            Err(line) => {
                failed.fetch_add(1, Ordering::SeqCst);
                line
            }
        };
        if let Err(e) = session.write(&line) {
            let mut slot = write_error.lock().unwrap_or_else(|e| e.into_inner());
            // A full disk or a closed device is the output's problem, not a bug: exit 2,
            // and no entry after it is planned.
            slot.get_or_insert(e);
            next.store(todo.len(), Ordering::SeqCst);
            break;
        }
    };
    std::thread::scope(|s| {
        for _ in 0..a.jobs.max(1) {
            s.spawn(worker);
        }
    });
    if let Some(e) = write_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    if INTERRUPTED.load(Ordering::SeqCst) {
        eprintln!(
            "interrupted: {} entries written to {}; rerun the same command to resume",
            ok.load(Ordering::SeqCst) + failed.load(Ordering::SeqCst),
            a.out.display()
        );
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    }
    if !a.quiet {
        eprintln!(
            "{} entries: {} planned, {} failed, {} already done, {} in other shards",
            session.entries(),
            ok.load(Ordering::SeqCst),
            failed.load(Ordering::SeqCst),
            session.shard_entries() - todo.len(),
            session.entries() - session.shard_entries()
        );
    }
    Ok(exit::ok())
}
