//! The names a user gives the damper options: one parser per option, owned here, that reads
//! back every name it prints, agrees with the names model files hold, and reads model lists the
//! same way for every command and the lab.

use mrlab_core::Choice;
use mrlab_damper::Preprocess;
use mrlab_damper::identify::ParamRanges;
use mrlab_damper::model::{CommandLaw, ModelKind, ModelSelection, ParamLaw};
use mrlab_damper::rig::GroupKey;

fn round_trips<T: Choice + std::fmt::Debug + std::fmt::Display + std::str::FromStr<Err = String>>() {
    for &v in T::ALL {
        assert_eq!(T::from_name(v.name()), Some(v), "{v:?}");
        assert_eq!(v.to_string().parse::<T>(), Ok(v), "{v:?}");
        for a in v.aliases() {
            assert_eq!(T::from_name(a), Some(v), "alias {a} of {v:?}");
        }
    }
    let names: Vec<&str> = T::ALL.iter().map(|v| v.name()).collect();
    let mut unique = names.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "names are distinct: {names:?}");
}

#[test]
fn every_option_reads_back_the_names_it_prints() {
    round_trips::<ModelKind>();
    round_trips::<CommandLaw>();
    round_trips::<ParamLaw>();
    round_trips::<ParamRanges>();
    round_trips::<GroupKey>();
    round_trips::<Preprocess>();
    assert_eq!(ModelKind::from_name("Bouc_Wen"), Some(ModelKind::BoucWen));
    assert_eq!(GroupKey::from_name("voltage"), Some(GroupKey::Command));
    assert_eq!(
        "cubic".parse::<ParamLaw>(),
        Err("expected constant, linear, quadratic or exponential, found 'cubic'".into())
    );
}

#[test]
fn model_files_hold_the_names_a_user_types() {
    // the serialised names of the laws, ranges and preprocessing are their option names, so a
    // model file's settings can be given back on the command line as written
    fn json<T: serde::Serialize>(v: T) -> String {
        serde_json::to_value(v).unwrap().as_str().unwrap().to_owned()
    }
    for &l in ParamLaw::ALL.iter() {
        assert_eq!(json(l), l.name());
    }
    for &l in <CommandLaw as Choice>::ALL {
        assert_eq!(json(l), l.name());
    }
    for &r in <ParamRanges as Choice>::ALL {
        assert_eq!(json(r), r.name());
    }
    for &p in <Preprocess as Choice>::ALL {
        assert_eq!(json(p), p.name());
    }
}

#[test]
fn model_lists_read_all_svr_and_none_alike_for_every_command() {
    let all = ModelSelection::parse(&["all"]).unwrap();
    assert_eq!(all.models, ModelKind::ALL.to_vec());
    assert!(all.svr && all.all);
    let none = ModelSelection::parse(&["none"]).unwrap();
    assert!(none.is_empty());
    assert!(ModelSelection::parse::<&str>(&[]).unwrap().is_empty());
    // comma separated or repeated, duplicates (also through aliases) dropped, order kept
    let s = ModelSelection::parse(&["tanh,spencer", "mbw", "BW", "svr"]).unwrap();
    assert_eq!(s.models, vec![ModelKind::Tanh, ModelKind::Spencer, ModelKind::BoucWen]);
    assert!(s.svr && !s.all);
    let e = ModelSelection::parse(&["spencer,bouc"]).unwrap_err();
    assert!(e.contains("unknown damper model 'bouc'") && e.contains("svr, all or none"), "{e}");
    for &m in ModelKind::ALL.iter() {
        assert!(e.contains(m.name()), "{e} lists {}", m.name());
    }
}
