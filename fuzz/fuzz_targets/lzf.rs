//! The LZF decoder: arbitrary streams are refused or decoded to exactly the declared length, and
//! what the compressor writes decodes back to its input.
#![no_main]

use grasp_core::cloud::io::lzf;
use libfuzzer_sys::fuzz_target;

/// Declared lengths beyond this are not worth the fuzzer's time: the decoder's memory does not
/// grow with them (it streams), and the PCD reader caps them by the point limit.
const MAX_DECLARED: usize = 1 << 20;

fuzz_target!(|data: &[u8]| {
    let Some((head, stream)) = data.split_first_chunk::<4>() else {
        return;
    };
    let declared = u32::from_le_bytes(*head) as usize % MAX_DECLARED;
    let mut produced = 0;
    if lzf::decompress_with(stream, declared, |offset, chunk| {
        assert_eq!(offset, produced, "chunks arrive in order");
        produced += chunk.len();
    })
    .is_ok()
    {
        assert_eq!(produced, declared);
    }
    let packed = lzf::compress(stream);
    assert_eq!(lzf::decompress(&packed, stream.len()).unwrap(), stream);
});
