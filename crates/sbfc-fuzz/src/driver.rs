//! The driver: runs a target on inputs under the limits, and fuzzes it — corpus inputs mutated
//! from a seed (half by structural edits of the document, half byte by byte), an input kept
//! when it makes an error never seen before (the errors stand in for coverage: each names a
//! different check).
//!
//! Each input runs on the calling thread inside `catch_unwind`; a watchdog thread aborts the
//! process if one input runs past [`Limits::abort`] (printing it first), and an input slower
//! than [`Limits::time`] or whose peak memory passes [`Limits::memory`] (measured by
//! [`CountingAlloc`](crate::alloc::CountingAlloc)) is a finding.

use std::collections::HashSet;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::{Mutex, Once};
use std::time::{Duration, Instant};

use crate::mutate::{Rng, mutate};
use crate::{Target, Verdict};

/// The promise: no input runs longer or takes more memory than this.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Wall time of one input (1 s).
    pub time: Duration,
    /// Peak live heap bytes of one input (1 GB).
    pub memory: usize,
    /// Wall time after which the watchdog aborts the process: an input this slow may never
    /// end (30 s).
    pub abort: Duration,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            time: Duration::from_secs(1),
            memory: 1_000_000_000,
            abort: Duration::from_secs(30),
        }
    }
}

/// A broken promise.
#[derive(Clone, Debug, PartialEq)]
pub enum FindingKind {
    /// The panic's message and location.
    Panic(String),
    /// The wall time (s).
    Hang(f64),
    /// The peak live heap bytes.
    Memory(usize),
    /// A promise broken without a panic (e.g. an error that names no file).
    Broken(String),
}

/// An input that breaks a promise.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    pub target: Target,
    pub kind: FindingKind,
    pub input: Vec<u8>,
}

impl Finding {
    /// One line: the target and what broke (the input is apart: it may be long).
    pub fn headline(&self) -> String {
        let what = match &self.kind {
            FindingKind::Panic(m) => format!("panic: {m}"),
            FindingKind::Hang(s) => format!("took {s:.2} s"),
            FindingKind::Memory(b) => format!("peak memory {:.0} MB", *b as f64 / 1e6),
            FindingKind::Broken(m) => m.clone(),
        };
        format!("{}: {what}", self.target.name())
    }

    /// A stable file name for the input: the kind and a hash of the bytes.
    pub fn file_name(&self) -> String {
        let kind = match self.kind {
            FindingKind::Panic(_) => "crash",
            FindingKind::Hang(_) => "hang",
            FindingKind::Memory(_) => "oom",
            FindingKind::Broken(_) => "broken",
        };
        format!("{kind}-{:016x}", hash(&self.input))
    }
}

/// What a fuzzing run did.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    pub executions: u64,
    /// Inputs that were valid (the rest were rejected with a clear error, or broke a promise).
    pub valid: u64,
    /// Inputs in the corpus at the end (seeds and kept inputs).
    pub corpus: usize,
    /// Distinct outcomes seen (valid, or each error with its numbers left out).
    pub outcomes: usize,
    pub seconds: f64,
    /// The slowest input (s) and the largest peak memory (bytes).
    pub slowest: f64,
    pub peak_memory: usize,
    pub findings: Vec<Finding>,
}

/// Runs `target` on each input, returns what broke a promise.
pub fn replay(target: Target, inputs: &[Vec<u8>], limits: Limits) -> Vec<Finding> {
    let mut stats = Stats::default();
    for input in inputs {
        execute(target, input, limits, &mut stats);
    }
    stats.findings
}

/// Fuzzes `target` for `executions` inputs mutated from `corpus` (the seeds, replayed first),
/// the choices drawn from `seed`. `on_finding` sees each finding as it is found.
pub fn fuzz(
    target: Target,
    mut corpus: Vec<Vec<u8>>,
    executions: u64,
    seed: u64,
    limits: Limits,
    on_finding: &mut dyn FnMut(&Finding),
) -> Stats {
    const MAX_CORPUS: usize = 4096;
    let started = Instant::now();
    let mut stats = Stats::default();
    let mut seen = HashSet::new();
    if corpus.is_empty() {
        corpus.push(Vec::new());
    }
    let mut rng = Rng::new(seed);
    let seeds = corpus.clone();
    let mut run = |input: &[u8], stats: &mut Stats| {
        let found = stats.findings.len();
        let verdict = execute(target, input, limits, stats);
        for f in &stats.findings[found..] {
            on_finding(f);
        }
        verdict
    };
    for input in &seeds {
        if let Some(v) = run(input, &mut stats) {
            seen.insert(signature(&v));
        }
    }
    while stats.executions < executions {
        // Half from the seeds: kept inputs are many, and most are further from valid.
        let pool = if rng.below(2) == 0 { &seeds } else { &corpus };
        let a = &pool[rng.below(pool.len())];
        let b = &corpus[rng.below(corpus.len())];
        // Half structural edits (past the syntax), half byte-level ones (the syntax itself).
        let input = match rng.below(2) {
            0 => crate::structured::mutate(target, &mut rng, a),
            _ => None,
        }
        .unwrap_or_else(|| mutate(&mut rng, a, b, target.dictionary()));
        if let Some(v) = run(&input, &mut stats)
            && seen.insert(signature(&v))
            && corpus.len() < MAX_CORPUS
        {
            corpus.push(input);
        }
    }
    stats.corpus = corpus.len();
    stats.outcomes = seen.len();
    stats.seconds = started.elapsed().as_secs_f64();
    stats
}

/// The verdict without its numbers, quoted text and paths: which check spoke.
fn signature(v: &Verdict) -> u64 {
    let text = match v {
        Verdict::Rejected(m) => m.as_str(),
        Verdict::Valid => "valid",
        Verdict::NotText => "not text",
    };
    // The message's own words, not what it quotes of the input (between ` or ").
    let mut h = DefaultHasher::new();
    let mut quoted = false;
    text.chars()
        .filter(|&c| {
            if c == '`' || c == '"' {
                quoted = !quoted;
            }
            !quoted && (c.is_ascii_alphabetic() || c == ' ')
        })
        .take(160)
        .for_each(|c| c.hash(&mut h));
    h.finish()
}

fn hash(bytes: &[u8]) -> u64 {
    let mut h = DefaultHasher::new();
    bytes.hash(&mut h);
    h.finish()
}

/// The input the watchdog is timing: its start, bytes and target.
static RUNNING: Mutex<Option<(Instant, Vec<u8>, Target)>> = Mutex::new(None);
/// Microseconds of the watchdog's abort limit (0: no watchdog yet).
static ABORT_AFTER: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static PANIC: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Once per process: a panic hook that records the message and location instead of
/// printing them, and the watchdog thread.
fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let recorded = PANIC.with(|p| {
                let mut p = p.borrow_mut();
                let fuzzing = p.is_some();
                if fuzzing {
                    let message = info
                        .payload()
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| info.payload().downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "(no message)".into());
                    let at = info
                        .location()
                        .map(|l| format!(" at {}:{}", l.file(), l.line()))
                        .unwrap_or_default();
                    *p = Some(format!("{message}{at}"));
                }
                fuzzing
            });
            if !recorded {
                previous(info);
            }
        }));
        std::thread::spawn(watchdog);
    });
}

fn watchdog() {
    loop {
        std::thread::sleep(Duration::from_millis(100));
        let abort = Duration::from_micros(ABORT_AFTER.load(Relaxed));
        let guard = RUNNING.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((start, input, target)) = guard.as_ref()
            && start.elapsed() > abort
        {
            let mut err = std::io::stderr().lock();
            let _ = writeln!(
                err,
                "\nsbfc-fuzz: {}: an input has run {:.1} s (the limit is {:.1} s): it hangs. \
                 The input:\n{}\n(end of input)",
                target.name(),
                start.elapsed().as_secs_f64(),
                abort.as_secs_f64(),
                String::from_utf8_lossy(input)
            );
            std::process::abort();
        }
    }
}

/// Runs one input; records a finding in `stats`; the verdict if the promise held.
fn execute(target: Target, input: &[u8], limits: Limits, stats: &mut Stats) -> Option<Verdict> {
    execute_with(target, &|data| target.run(data), input, limits, stats)
}

/// [`execute`] with `run` standing in for the target's code (the driver's own tests).
fn execute_with(
    target: Target,
    run: &dyn Fn(&[u8]) -> Result<Verdict, String>,
    input: &[u8],
    limits: Limits,
    stats: &mut Stats,
) -> Option<Verdict> {
    install();
    ABORT_AFTER.store(limits.abort.as_micros() as u64, Relaxed);
    *RUNNING.lock().unwrap_or_else(|e| e.into_inner()) =
        Some((Instant::now(), input.to_vec(), target));
    PANIC.with(|p| *p.borrow_mut() = Some(String::new()));
    let base = crate::alloc::start(input);
    let started = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| run(input)));
    let mut seconds = started.elapsed().as_secs_f64();
    let limit = limits.time.as_secs_f64();
    if seconds > limit && seconds < 2.0 * limit && matches!(result, Ok(Ok(_))) {
        // Wall time counts the time the process waited for a core too: a slow input (but not
        // a very slow one) runs once more, and the faster run counts.
        let again = Instant::now();
        if let Some(running) = RUNNING.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            running.0 = again;
        }
        let _ = catch_unwind(AssertUnwindSafe(|| run(input)));
        seconds = seconds.min(again.elapsed().as_secs_f64());
    }
    let peak = crate::alloc::finish(base);
    *RUNNING.lock().unwrap_or_else(|e| e.into_inner()) = None;
    let panic = PANIC.with(|p| p.borrow_mut().take());
    stats.executions += 1;
    stats.slowest = stats.slowest.max(seconds);
    stats.peak_memory = stats.peak_memory.max(peak);
    if matches!(result, Ok(Ok(Verdict::Valid))) {
        stats.valid += 1;
    }
    let kind = match result {
        Err(_) => FindingKind::Panic(panic.unwrap_or_default()),
        Ok(Err(broken)) => FindingKind::Broken(broken),
        Ok(Ok(_)) if seconds > limits.time.as_secs_f64() => FindingKind::Hang(seconds),
        Ok(Ok(_)) if peak > limits.memory => FindingKind::Memory(peak),
        Ok(Ok(verdict)) => return Some(verdict),
    };
    stats.findings.push(Finding {
        target,
        kind,
        input: input.to_vec(),
    });
    None
}

/// The files under `dir` (one level of subfolders too, e.g. `crashes/`), sorted by path,
/// with their bytes.
pub fn corpus_files(dir: &std::path::Path) -> Vec<(std::path::PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            if path.is_dir() {
                dirs.push(path);
            } else if let Ok(bytes) = std::fs::read(&path) {
                files.push((path, bytes));
            }
        }
    }
    files.sort();
    files
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(run: &dyn Fn(&[u8]) -> Result<Verdict, String>, limits: Limits) -> Vec<FindingKind> {
        // One input at a time: the peak memory is the process's.
        static SERIAL: Mutex<()> = Mutex::new(());
        let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let mut stats = Stats::default();
        execute_with(Target::Urdf, run, b"input", limits, &mut stats);
        stats.findings.into_iter().map(|f| f.kind).collect()
    }

    #[test]
    fn a_panic_is_found_with_its_message_and_location() {
        let kinds = one(&|_| panic!("boom {}", 7), Limits::default());
        let [FindingKind::Panic(m)] = kinds.as_slice() else {
            panic!("{kinds:?}")
        };
        assert!(
            m.starts_with("boom 7 at ") && m.contains("driver.rs"),
            "{m}"
        );
    }

    #[test]
    fn an_input_over_the_time_limit_is_found() {
        let limits = Limits {
            time: Duration::from_millis(20),
            ..Limits::default()
        };
        let slow = |_: &[u8]| {
            std::thread::sleep(Duration::from_millis(50));
            Ok(Verdict::Valid)
        };
        assert!(matches!(one(&slow, limits)[..], [FindingKind::Hang(s)] if s >= 0.05));
        assert!(one(&|_| Ok(Verdict::Valid), limits).is_empty());
    }

    #[test]
    fn an_input_over_the_memory_limit_is_found() {
        let limits = Limits {
            memory: 10_000_000,
            ..Limits::default()
        };
        let big = |_: &[u8]| {
            let v = vec![1u8; 50_000_000];
            std::hint::black_box(&v);
            Ok(Verdict::Valid)
        };
        assert!(matches!(one(&big, limits)[..], [FindingKind::Memory(b)] if b >= 50_000_000));
    }

    #[test]
    fn a_broken_promise_is_found() {
        let kinds = one(&|_| Err("unclear".into()), Limits::default());
        assert_eq!(kinds, [FindingKind::Broken("unclear".into())]);
    }

    #[test]
    fn signatures_ignore_quoted_input_and_numbers() {
        let a = Verdict::Rejected("f: `a.b`: expected a number, got 3".into());
        let b = Verdict::Rejected("f: `c`: expected a number, got 12.5".into());
        let c = Verdict::Rejected("f: `c`: expected a string".into());
        assert_eq!(signature(&a), signature(&b));
        assert_ne!(signature(&a), signature(&c));
    }
}
