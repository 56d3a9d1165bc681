//! Any bytes through the one reader (PLY, LAS/LAZ, PCD): an error or a file
//! that writes back in every encoding of its container and reads again.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(
    init: {
        // The laz crate (vendor/laz) trips overflow checks on corrupt
        // streams in this build (release builds wrap); colorsmooth catches
        // such panics and reports an error (io/las/mod.rs `guarded`). Let them
        // unwind to that catch instead of aborting here; any other panic is
        // a finding.
        let abort = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !info.location().is_some_and(|l| l.file().contains("vendor/laz/")) {
                abort(info)
            }
        }));
    },
    |data: &[u8]| {
        colorsmooth::fuzzing::cloud_file(data);
    }
);
