//! Test records: the real preprocessed Quiroz records (columns t [s], x [mm], v [mm/s], F [N]).

use mrlab_damper::{Command, CommandKind, RawRig, RigRecord};

/// Conditions from a Quiroz file stem `10mm1Hz0x25A`: (amplitude m, frequency Hz, current A).
pub fn conditions(stem: &str) -> (f64, f64, f64) {
    let s = stem.replace('x', ".");
    let (amp, rest) = s.split_once("mm").expect("mm");
    let (f, rest) = rest.split_once("Hz").expect("Hz");
    let i = rest.trim_end_matches('A');
    (amp.parse::<f64>().expect("amp") * 1e-3, f.parse().expect("f"), i.parse().expect("i"))
}

/// Reads one preprocessed Quiroz record, or `None` (skip) without the shared data.
pub fn quiroz(stem: &str) -> Option<RigRecord> {
    let p = mrlab_refdata::shared::path(&format!("quiroz-mr-damper/preprocessed/{stem}.txt"), "quiroz record")?;
    let text = std::fs::read_to_string(&p).expect("read");
    let (mut t, mut x, mut v, mut f) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let c: Vec<f64> = line.split_whitespace().map(|s| s.parse().expect("number")).collect();
        t.push(c[0]);
        x.push(c[1] * 1e-3);
        v.push(c[2] * 1e-3);
        f.push(c[3]);
    }
    let (amp, freq, cur) = conditions(stem);
    Some(
        RigRecord::new(RawRig {
            id: stem.into(),
            source: p.display().to_string(),
            sha256: String::new(),
            t_s: Some(t),
            x_m: Some(x),
            v_m_s: Some(v),
            f_n: Some(f),
            command: Some(Command::Constant { value: cur, kind: CommandKind::Current }),
            nominal_frequency_hz: Some(freq),
            nominal_amplitude_m: Some(amp),
            ..RawRig::default()
        })
        .expect("valid record"),
    )
}

/// Every preprocessed Quiroz stem, sorted.
pub fn quiroz_stems() -> Vec<String> {
    let Some(dir) = mrlab_refdata::shared::path("quiroz-mr-damper/preprocessed", "quiroz records") else {
        return Vec::new();
    };
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter_map(|e| e.path().file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    v.sort();
    v
}
