//! The `tune_state` target of sbfc-fuzz under libFuzzer (docs/fuzzing.md): a broken promise that
//! is not a panic panics here, so libFuzzer reports it.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Err(broken) = sbfc_fuzz::Target::TuneState.run(data) {
        panic!("{broken}");
    }
});
