//! Writes a synthetic damper-rig DAQ export of a given size, in the format of the UTFSM MTS
//! press (`Sample Number, Date/Time, CHANNEL0, CHANNEL1, Events`, CRLF, 1 kHz), for the ingest
//! benchmark. The signal is a 3 Hz, 5 mm sine with a Bingham-like force, deterministic.
//!
//! Usage: `gen-daq OUT_FILE SIZE_MIB`

use std::io::Write as _;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(out), Some(mb)) = (args.get(1), args.get(2).and_then(|s| s.parse::<u64>().ok())) else {
        eprintln!("usage: gen-daq OUT_FILE SIZE_MB");
        std::process::exit(2);
    };
    let target = mb * 1024 * 1024;
    // rows are ~57 bytes; estimate the count so the header's Sample Count is exact
    let mut body = Vec::with_capacity(1 << 22);
    let file = std::fs::File::create(out).unwrap_or_else(|e| panic!("{out}: {e}"));
    let mut w = std::io::BufWriter::with_capacity(1 << 22, file);
    let row = |s: u64, buf: &mut Vec<u8>| {
        let t = (s - 1) as f64 * 1e-3;
        let x = 0.5 * (2.0 * std::f64::consts::PI * 3.0 * t).sin() - 3.0;
        let v = (2.0 * std::f64::consts::PI * 3.0 * t).cos();
        let f = 0.9 * v.signum() * (1.0 - (-v.abs() * 8.0).exp()) + 0.1 * v;
        let ms = (s - 1) % 1000;
        let secs = 23 + (s - 1) / 1000;
        let _ = write!(
            buf,
            "{s:>10},   05/13/2022 05:{:02}:{:02}.{ms:03} PM, {x:.4}, {f:.4}\r\n",
            4 + (secs / 60) % 60,
            secs % 60
        );
    };
    let mut probe = Vec::new();
    row(1234567, &mut probe);
    // rows differ by a sign character at most: size the count so the file reaches the target
    let n = target.div_ceil(probe.len() as u64 - 1);
    let _ = write!(
        w,
        "Header Size:  7\r\nVersion:  2\r\nSampling Interval:  0.001\r\nSampling Rate:  1000\r\nSample Count:  \
            {n}\r\nDevice Serial Number:  0\r\nSample Number, Date/Time, CHANNEL0, CHANNEL1, Events\r\n"
    );
    for s in 1..=n {
        row(s, &mut body);
        if body.len() > (1 << 22) {
            let _ = w.write_all(&body);
            body.clear();
        }
    }
    let _ = w.write_all(&body);
    let _ = w.flush();
    eprintln!("wrote {n} samples to {out}");
}
