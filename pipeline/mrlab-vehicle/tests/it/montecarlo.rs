//! Monte Carlo sweeps: shards merge to the full sweep, results do not depend on the thread
//! count, common random numbers, and the confidence intervals.

use mrlab_vehicle::control::{ControlParams, ControllerKind};
use mrlab_vehicle::damper::PolyDamper;
use mrlab_vehicle::montecarlo::{self, Estimate, RoadModel, Shard, SweepSpec, Vehicle};
use mrlab_vehicle::quarter::{Integrator, QuarterCar};
use mrlab_vehicle::road::RoadClass;

use crate::common::{PID, RULES, SHEAR};

fn spec() -> SweepSpec {
    SweepSpec {
        vehicle: Vehicle::QuarterCar(QuarterCar::TABLE_8_5),
        road: RoadModel::FilteredWhiteNoise,
        classes: vec![RoadClass::B, RoadClass::D],
        speeds_m_s: vec![15.0, 30.0],
        controllers: vec![ControllerKind::Passive, ControllerKind::Fuzzy, ControllerKind::SkyhookOnOff],
        first_seed: 100,
        realisations: 3,
        duration_s: 6.0,
        dt_s: 1e-3,
        warmup_s: 1.0,
        control: ControlParams::thesis(RULES, PID),
        damper: PolyDamper::table_8_1(SHEAR).into(),
        // the linear tyre: the class-scaling check below holds only while no wheel leaves the road
        tyre: mrlab_vehicle::quarter::TyreContact::Bilateral,
        integrator: Integrator::Rk4,
    }
}

#[test]
fn shards_merge_to_the_full_sweep_for_any_thread_count() {
    let s = spec();
    let full1 = montecarlo::run(&s, Shard::ALL, 1, &mut |_, _| {}).expect("1 thread");
    let full2 = montecarlo::run(&s, Shard::ALL, 2, &mut |_, _| {}).expect("2 threads");
    assert_eq!(full1.records, full2.records, "bit-identical across thread counts");
    assert_eq!(full1.records.len(), 2 * 2 * 3 * 3);
    let parts: Vec<_> =
        (1..=3).map(|i| montecarlo::run(&s, Shard { index: i, count: 3 }, 2, &mut |_, _| {}).expect("shard")).collect();
    // merge in a scrambled order
    let merged = montecarlo::merge(&[parts[2].clone(), parts[0].clone(), parts[1].clone()]).expect("merge");
    assert!(merged.is_complete());
    assert_eq!(merged.records, full1.records);
    assert!(montecarlo::merge(&[parts[0].clone(), parts[0].clone()]).is_err(), "duplicate shard refused");
    let mut other = parts[1].clone();
    other.spec.first_seed = 7;
    assert!(montecarlo::merge(&[parts[0].clone(), other]).is_err(), "different sweep refused");
    assert!(Shard::parse("0/3").is_err() && Shard::parse("4/3").is_err() && Shard::parse("x").is_err());
    assert_eq!(Shard::parse("2/3").expect("ok"), Shard { index: 2, count: 3 });
}

#[test]
fn controllers_share_road_realisations_and_differences_are_paired() {
    let s = spec();
    let r = montecarlo::run(&s, Shard::ALL, 2, &mut |_, _| {}).expect("run");
    let sums = montecarlo::summarize(&r, ControllerKind::Passive);
    let passive = sums
        .iter()
        .find(|x| x.controller == ControllerKind::Passive && x.class == RoadClass::D && x.speed_m_s == 30.0)
        .expect("row");
    // the reference against itself: exactly zero reduction with zero spread
    assert_eq!(passive.acc_reduction_pct.mean, 0.0);
    assert_eq!(passive.acc_reduction_pct.ci95, 0.0);
    // road class D has 16x the PSD of class B: for the linear passive car every RMS response
    // scales with sqrt(Gd), i.e. exactly 4x on the same (seeded) white-noise sequence
    let b = sums
        .iter()
        .find(|x| x.controller == ControllerKind::Passive && x.class == RoadClass::B && x.speed_m_s == 30.0)
        .expect("row");
    assert!((passive.rms_acc.mean / b.rms_acc.mean - 4.0).abs() < 1e-9, "{}", passive.rms_acc.mean / b.rms_acc.mean);
}

#[test]
fn student_t_interval() {
    // n = 5, mean 3, s² = 2.5: half-width t(0.975, 4) s/√5 = 2.776445 · 0.707107
    let e = Estimate::from(&[1.0, 2.0, 3.0, 4.0, 5.0]);
    assert!((e.mean - 3.0).abs() < 1e-15);
    assert!((e.ci95 - 2.776445105 * (2.5f64 / 5.0).sqrt()).abs() < 1e-6, "{}", e.ci95);
}
