//! Throwaway harness: compiles domegen's `src/osgt.rs` on its own (rustc, std only) and
//! writes `.osgt` files from meshes dumped by `glb_to_mesh.mjs`, so the OSG tools can be
//! tested on domegen's real geometry before the CLI has an `--osgt` flag.
//!
//!     CARGO_PKG_VERSION=x rustc --edition 2021 -O clients/dev/osgt_harness.rs -o H
//!     H IN.mesh OUT.osgt [--z-up]
#[path = "../../src/osgt.rs"]
#[allow(dead_code)]
mod osgt;

use std::io::{BufWriter, Read};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: osgt_harness IN.mesh OUT.osgt [--z-up]");
        std::process::exit(2);
    }
    let z_up = args.iter().any(|a| a == "--z-up");
    let mut raw = Vec::new();
    std::fs::File::open(&args[1])
        .and_then(|mut f| f.read_to_end(&mut raw))
        .expect("read mesh");
    let mut off = 0usize;
    let mut u32_at = |raw: &[u8]| {
        let v = u32::from_le_bytes(raw[off..off + 4].try_into().unwrap());
        off += 4;
        v
    };
    let (nv, ni, has_n, has_c) = (
        u32_at(&raw) as usize,
        u32_at(&raw) as usize,
        u32_at(&raw),
        u32_at(&raw),
    );
    let mut vec3s = |n: usize| -> Vec<[f32; 3]> {
        (0..n)
            .map(|_| {
                let mut t = [0f32; 3];
                for c in &mut t {
                    *c = f32::from_le_bytes(raw[off..off + 4].try_into().unwrap());
                    off += 4;
                }
                t
            })
            .collect()
    };
    let mut pos = vec3s(nv);
    let mut nrm = if has_n == 1 { vec3s(nv) } else { Vec::new() };
    let col = if has_c == 1 { vec3s(nv) } else { Vec::new() };
    let idx: Vec<u32> = (0..ni)
        .map(|k| u32::from_le_bytes(raw[off + 4 * k..off + 4 * k + 4].try_into().unwrap()))
        .collect();
    if z_up {
        pos.iter_mut().for_each(|p| *p = osgt::y_up_to_z_up(*p));
        nrm.iter_mut().for_each(|p| *p = osgt::y_up_to_z_up(*p));
    }
    let f = std::fs::File::create(&args[2]).expect("create output");
    let mut w = BufWriter::new(f);
    osgt::write_osgt(&mut w, &pos, &nrm, &col, &idx).expect("write_osgt");
    use std::io::Write;
    w.flush().expect("flush");
}
