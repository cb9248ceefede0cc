//! Monte Carlo sweeps over road realisations: every controller runs on the same road
//! realisation of each (class, speed, seed) job (common random numbers), jobs run in parallel
//! over cores, and a sweep can be split into shards whose results merge.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF as _, StudentsT};

use crate::control::{ControlParams, ControllerKind};
use crate::damper::DamperModel;
use crate::quarter::{Integrator, QuarterCar, RideMetrics, RoadInput, RunSettings};
use crate::road::{self, RoadClass};
use crate::three_wheeler::{ThreeWheeler, ThreeWheelerMetrics};
use crate::{Result, VehicleError};
use mrlab_core::trace::NullTrace;

/// Which vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Vehicle {
    /// Quarter car.
    QuarterCar(QuarterCar),
    /// Three-wheeler.
    ThreeWheeler(ThreeWheeler),
}

/// How random roads are generated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RoadModel {
    /// Eq. 8.4 filtered white noise in time (one track; the thesis's road).
    FilteredWhiteNoise,
    /// Harmonic superposition in space, 0.011-8 cycles/m, tracks correlated by the
    /// exponential coherence with parameter `rho`, rear wheels delayed by the wheelbase.
    Harmonic {
        /// Coherence parameter ρ of `exp(−ρ n Δy)`.
        rho: f64,
    },
}

/// A sweep definition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Vehicle.
    pub vehicle: Vehicle,
    /// Road model.
    pub road: RoadModel,
    /// Road classes.
    pub classes: Vec<RoadClass>,
    /// Speeds [m/s].
    pub speeds_m_s: Vec<f64>,
    /// Controllers, all run on every realisation.
    pub controllers: Vec<ControllerKind>,
    /// First road seed.
    pub first_seed: u64,
    /// Number of realisations per (class, speed).
    pub realisations: usize,
    /// Simulated time per run [s].
    pub duration_s: f64,
    /// Time step [s].
    pub dt_s: f64,
    /// Warm-up left out of the metrics [s].
    pub warmup_s: f64,
    /// Controller parameters.
    pub control: ControlParams,
    /// MR damper.
    pub damper: DamperModel,
    /// Integrator.
    pub integrator: Integrator,
    /// Tyre contact.
    #[serde(default)]
    pub tyre: crate::quarter::TyreContact,
}

/// One (class, speed, seed) realisation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// Position in the sweep's job list.
    pub index: usize,
    /// Road class.
    pub class: RoadClass,
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Road seed.
    pub seed: u64,
}

/// Metrics of one controller on one realisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The realisation.
    pub job: Job,
    /// Controller.
    pub controller: ControllerKind,
    /// Ride metrics (sprung/bounce).
    pub ride: RideMetrics,
    /// Three-wheeler metrics.
    pub three_wheeler: Option<ThreeWheelerMetrics>,
}

/// A shard `i/n` (1-based): jobs whose index ≡ i − 1 (mod n); one vocabulary for every sweep.
pub use mrlab_core::Shard;

/// Results of a sweep or of a shard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// The spec (so that shards of different sweeps are never merged).
    pub spec: SweepSpec,
    /// Shards included (1-based indices) out of `shard_count`.
    pub shards: Vec<usize>,
    /// Total number of shards.
    pub shard_count: usize,
    /// Records ordered by job index, then controller order of the spec.
    pub records: Vec<RunRecord>,
}

impl SweepSpec {
    /// Validates the spec.
    ///
    /// # Errors
    /// Empty lists, non-positive times or speeds.
    pub fn check(&self) -> Result<()> {
        if self.classes.is_empty()
            || self.speeds_m_s.is_empty()
            || self.controllers.is_empty()
            || self.realisations == 0
        {
            return Err(VehicleError::Settings(
                "sweep needs at least one class, speed, controller and realisation".into(),
            ));
        }
        if self.speeds_m_s.iter().any(|v| !(*v > 0.0 && v.is_finite())) {
            return Err(VehicleError::Settings("speeds must be positive".into()));
        }
        if !(self.dt_s > 0.0) || !(self.duration_s > self.warmup_s + 16.0 * self.dt_s) || self.warmup_s < 0.0 {
            return Err(VehicleError::Settings(format!(
                "need dt > 0 and duration ({} s) longer than the warm-up ({} s)",
                self.duration_s, self.warmup_s
            )));
        }
        if matches!(self.vehicle, Vehicle::ThreeWheeler(_)) && self.road == RoadModel::FilteredWhiteNoise {
            return Err(VehicleError::Settings(
                "the three-wheeler needs spatially correlated tracks: use the harmonic road model".into(),
            ));
        }
        Ok(())
    }

    /// All jobs in stable order: class, then speed, then seed.
    pub fn jobs(&self) -> Vec<Job> {
        let mut out = Vec::new();
        for &class in &self.classes {
            for &speed_m_s in &self.speeds_m_s {
                for r in 0..self.realisations {
                    out.push(Job { index: out.len(), class, speed_m_s, seed: self.first_seed + r as u64 });
                }
            }
        }
        out
    }

    /// Number of samples per run.
    pub fn samples(&self) -> usize {
        (self.duration_s / self.dt_s).round() as usize + 1
    }

    /// The road input of a job.
    pub fn road_input(&self, job: &Job) -> RoadInput {
        let n = self.samples();
        match (&self.vehicle, self.road) {
            (Vehicle::QuarterCar(_), RoadModel::FilteredWhiteNoise) => {
                let (z, _) = road::filtered_white_noise(job.class, job.speed_m_s, self.dt_s, n, job.seed);
                RoadInput { dt_s: self.dt_s, z_m: vec![z] }
            }
            (v, RoadModel::Harmonic { rho }) => {
                let (ys, delay): (Vec<f64>, f64) = match v {
                    Vehicle::QuarterCar(_) => (vec![0.0], 0.0),
                    Vehicle::ThreeWheeler(t) => (t.track_y_m().to_vec(), t.wheelbase_m()),
                };
                let length = job.speed_m_s * self.duration_s + delay + 1.0;
                let dx = 0.05;
                let tracks = road::correlated_tracks(job.class, length, dx, road::N00, 8.0, &ys, rho, job.seed);
                let z_m = tracks
                    .iter()
                    .enumerate()
                    .map(|(j, p)| {
                        p.to_time(job.speed_m_s, self.dt_s, n, if j == 0 && delay > 0.0 { delay } else { 0.0 }).0
                    })
                    .collect();
                RoadInput { dt_s: self.dt_s, z_m }
            }
            (Vehicle::ThreeWheeler(_), RoadModel::FilteredWhiteNoise) => RoadInput { dt_s: self.dt_s, z_m: Vec::new() },
        }
    }

    /// Runs every controller on one job.
    ///
    /// # Errors
    /// Simulation settings errors.
    pub fn run_job(&self, job: &Job) -> Result<Vec<RunRecord>> {
        let road = self.road_input(job);
        self.controllers
            .iter()
            .map(|&controller| {
                let s = RunSettings {
                    controller,
                    control: self.control.clone(),
                    damper: self.damper.clone(),
                    integrator: self.integrator,
                    warmup_s: self.warmup_s,
                    tyre: self.tyre,
                };
                match &self.vehicle {
                    Vehicle::QuarterCar(car) => {
                        let r = crate::quarter::simulate(car, &road, &s, "", &mut NullTrace)?;
                        Ok(RunRecord { job: *job, controller, ride: r.metrics, three_wheeler: None })
                    }
                    Vehicle::ThreeWheeler(car) => {
                        let r = crate::three_wheeler::simulate(car, &road, &s, "", &mut NullTrace)?;
                        Ok(RunRecord { job: *job, controller, ride: r.metrics.ride, three_wheeler: Some(r.metrics) })
                    }
                }
            })
            .collect()
    }
}

/// Runs the jobs of `shard` on `threads` worker threads (0: all cores). Results do not depend
/// on the thread count. `on_done` is called from the calling thread with the number of jobs
/// finished so far and the total.
///
/// # Errors
/// An invalid spec or a failing run.
pub fn run(
    spec: &SweepSpec,
    shard: Shard,
    threads: usize,
    on_done: &mut dyn FnMut(usize, usize),
) -> Result<SweepResult> {
    spec.check()?;
    let jobs: Vec<Job> = spec.jobs().into_iter().filter(|j| shard.holds(j.index)).collect();
    let threads = if threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { threads }
        .min(jobs.len().max(1));
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<Vec<RunRecord>>>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= jobs.len() {
                        break;
                    }
                    let r = spec.run_job(&jobs[k]);
                    if let Ok(mut s) = slots.lock() {
                        s[k] = Some(r);
                    }
                    done.fetch_add(1, Ordering::Release);
                }
            });
        }
        let mut last = usize::MAX;
        loop {
            let d = done.load(Ordering::Acquire);
            if d != last {
                on_done(d, jobs.len());
                last = d;
            }
            if d >= jobs.len() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    });
    let slots = slots.into_inner().map_err(|_| VehicleError::Settings("a worker thread panicked".into()))?;
    let mut records = Vec::new();
    for s in slots {
        match s {
            Some(Ok(r)) => records.extend(r),
            Some(Err(e)) => return Err(e),
            None => return Err(VehicleError::Settings("a worker thread panicked".into())),
        }
    }
    Ok(SweepResult { spec: spec.clone(), shards: vec![shard.index], shard_count: shard.count, records })
}

/// Merges shard results of one sweep.
///
/// # Errors
/// Results of different sweeps or shard counts, or the same shard twice.
pub fn merge(parts: &[SweepResult]) -> Result<SweepResult> {
    let Some(first) = parts.first() else {
        return Err(VehicleError::Settings("nothing to merge".into()));
    };
    let mut shards = Vec::new();
    let mut records = Vec::new();
    for p in parts {
        if p.spec != first.spec || p.shard_count != first.shard_count {
            return Err(VehicleError::Settings(
                "cannot merge results of different sweeps (spec or shard count differ)".into(),
            ));
        }
        for s in &p.shards {
            if shards.contains(s) {
                return Err(VehicleError::Settings(format!("shard {s}/{} appears twice", p.shard_count)));
            }
            shards.push(*s);
        }
        records.extend(p.records.iter().cloned());
    }
    shards.sort_unstable();
    let order = |c: ControllerKind| first.spec.controllers.iter().position(|k| *k == c).unwrap_or(usize::MAX);
    records.sort_by(|a, b| a.job.index.cmp(&b.job.index).then(order(a.controller).cmp(&order(b.controller))));
    Ok(SweepResult { spec: first.spec.clone(), shards, shard_count: first.shard_count, records })
}

impl SweepResult {
    /// True when every shard is present.
    pub fn is_complete(&self) -> bool {
        self.shards.len() == self.shard_count
    }
}

/// Mean with a 95 % Student-t confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Sample mean.
    pub mean: f64,
    /// Half-width of the 95 % confidence interval (NaN for one sample).
    pub ci95: f64,
    /// Sample count.
    pub n: usize,
}

impl Estimate {
    /// From samples.
    pub fn from(x: &[f64]) -> Self {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n.max(1) as f64;
        if n < 2 {
            return Self { mean, ci95: f64::NAN, n };
        }
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map_or(1.96, |d| d.inverse_cdf(0.975));
        Self { mean, ci95: t * (var / n as f64).sqrt(), n }
    }
}

/// Summary of one controller at one (class, speed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Road class.
    pub class: RoadClass,
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Controller.
    pub controller: ControllerKind,
    /// RMS sprung acceleration [m/s²].
    #[serde(rename = "rms_acc_m_s2")]
    pub rms_acc: Estimate,
    /// Wk-weighted RMS acceleration [m/s²].
    #[serde(rename = "aw_rms_m_s2")]
    pub aw_rms: Estimate,
    /// RMS road holding [m].
    #[serde(rename = "rms_road_holding_m")]
    pub road_holding: Estimate,
    /// RMS suspension travel [m].
    #[serde(rename = "rms_travel_m")]
    pub travel: Estimate,
    /// RMS dynamic tyre force [N].
    #[serde(rename = "rms_tyre_force_n")]
    pub tyre_force: Estimate,
    /// Paired reduction of RMS acceleration vs the reference controller [%].
    pub acc_reduction_pct: Estimate,
    /// Paired reduction of RMS road holding vs the reference [%].
    pub holding_reduction_pct: Estimate,
    /// Paired reduction of the acceleration resonance amplitude vs the reference [%].
    pub resonance_reduction_pct: Estimate,
}

/// Paired change of `f` for `controller` against `reference`, in per cent (negative: the
/// controller lowers the metric), on the roads of `class` at one speed (`Some`) or every speed
/// (`None`): `100 (f(run) / f(reference run) − 1)` per realisation, averaged with a Student-t
/// 95 % interval. Pairing by realisation cancels the road-to-road spread.
pub fn paired_change_pct(
    r: &SweepResult,
    class: RoadClass,
    speed: Option<f64>,
    controller: ControllerKind,
    reference: ControllerKind,
    f: &dyn Fn(&RunRecord) -> f64,
) -> Estimate {
    let at = |x: &&RunRecord| x.job.class == class && speed.is_none_or(|s| x.job.speed_m_s == s);
    let base: Vec<&RunRecord> = r.records.iter().filter(at).filter(|x| x.controller == reference).collect();
    let v: Vec<f64> = r
        .records
        .iter()
        .filter(at)
        .filter(|x| x.controller == controller)
        .filter_map(|x| base.iter().find(|b| b.job.index == x.job.index).map(|b| 100.0 * (f(x) / f(b) - 1.0)))
        .collect();
    Estimate::from(&v)
}

/// Paired reduction of `f` for `controller` against `reference`, in per cent (positive: the
/// controller lowers the metric), pooled over every speed and realisation of `class`:
/// `100 (1 − f(run) / f(reference run))` per realisation, averaged with a Student-t 95 %
/// interval.
pub fn paired_reduction_pct(
    r: &SweepResult,
    class: RoadClass,
    controller: ControllerKind,
    reference: ControllerKind,
    f: &dyn Fn(&RunRecord) -> f64,
) -> Estimate {
    let base: Vec<&RunRecord> =
        r.records.iter().filter(|x| x.job.class == class && x.controller == reference).collect();
    let v: Vec<f64> = r
        .records
        .iter()
        .filter(|x| x.job.class == class && x.controller == controller)
        .filter_map(|x| base.iter().find(|b| b.job.index == x.job.index).map(|b| 100.0 * (1.0 - f(x) / f(b))))
        .collect();
    Estimate::from(&v)
}

/// Summaries per (class, speed, controller) with paired reductions against `reference`
/// (computed per realisation, so the road-to-road spread cancels).
pub fn summarize(result: &SweepResult, reference: ControllerKind) -> Vec<Summary> {
    let spec = &result.spec;
    let mut out = Vec::new();
    for &class in &spec.classes {
        for &speed in &spec.speeds_m_s {
            let at = |c: ControllerKind| -> Vec<&RunRecord> {
                result
                    .records
                    .iter()
                    .filter(|r| r.job.class == class && r.job.speed_m_s == speed && r.controller == c)
                    .collect()
            };
            let base = at(reference);
            for &c in &spec.controllers {
                let rs = at(c);
                if rs.is_empty() {
                    continue;
                }
                let col = |f: &dyn Fn(&RideMetrics) -> f64| {
                    Estimate::from(&rs.iter().map(|r| f(&r.ride)).collect::<Vec<_>>())
                };
                let paired = |f: &dyn Fn(&RideMetrics) -> f64| {
                    let v: Vec<f64> = rs
                        .iter()
                        .filter_map(|r| {
                            base.iter()
                                .find(|b| b.job.seed == r.job.seed)
                                .map(|b| 100.0 * (1.0 - f(&r.ride) / f(&b.ride)))
                        })
                        .collect();
                    Estimate::from(&v)
                };
                out.push(Summary {
                    class,
                    speed_m_s: speed,
                    controller: c,
                    rms_acc: col(&|m| m.rms_acc_m_s2),
                    aw_rms: col(&|m| m.aw_rms_m_s2),
                    road_holding: col(&|m| m.rms_road_holding_m),
                    travel: col(&|m| m.rms_travel_m),
                    tyre_force: col(&|m| m.rms_tyre_force_n),
                    acc_reduction_pct: paired(&|m| m.rms_acc_m_s2),
                    holding_reduction_pct: paired(&|m| m.rms_road_holding_m),
                    resonance_reduction_pct: paired(&|m| m.acc_peak_amp),
                });
            }
        }
    }
    out
}
