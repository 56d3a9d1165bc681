//! Any bytes through the one reader (PLY, LAS/LAZ, PCD): an error or a file
//! that writes back in every encoding of its container and reads again.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    colorsmooth::fuzzing::cloud_file(data);
});
