//! mrlab-trace: simulation traces to rerun recordings.
//!
//! [`RrdWriter`] is a [`TraceObserver`]: pass it to a simulator and every finished run is
//! written to the recording as scalar time series (`send_columns`, one chunk per series, on a
//! `time` duration timeline) under `<vehicle>/<road>/<controller>/<group>/<quantity>`, with the
//! unit in each series' name. [`RrdWriter::finish`] adds a blueprint (one tab per run, named
//! after the run; one time-series plot per group and unit, see [`views_of`]), names the
//! recording after its file, and moves the finished file into place atomically.
//! [`read_summary`] decodes a recording with rerun's own decoder and lists entity paths and
//! sample counts.
//!
//! Built without the `rerun` feature the writer reports that the binary has no rerun support.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mrlab_core::trace::{TraceObserver, TraceSet};

/// Errors of the trace stage.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The recording could not be created or written.
    #[error("{path}: {message}")]
    Write {
        /// The recording.
        path: String,
        /// What failed.
        message: String,
    },
    /// The recording could not be decoded.
    #[error("{path}: not a readable rerun recording: {message}")]
    Read {
        /// The recording.
        path: String,
        /// What failed.
        message: String,
    },
    /// This build has no rerun support.
    #[error("this mrlab was built without rerun support (enable the `rerun` feature of mrlab-trace)")]
    Unsupported,
}

/// Result alias.
pub type Result<T> = std::result::Result<T, TraceError>;

/// Where a recording is streamed live, besides its `.rrd` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Live {
    /// A running viewer's gRPC proxy (`rerun+http://127.0.0.1:9876/proxy`, rerun's default).
    Connect(String),
    /// Start a viewer from the `rerun` executable on PATH and stream to it.
    Spawn,
}

/// rerun's default viewer address.
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Entity paths and sample counts found in a recording.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecordingSummary {
    /// Samples per entity path on the `time` timeline.
    pub samples: BTreeMap<String, usize>,
    /// Whether a blueprint store was found.
    pub has_blueprint: bool,
    /// Whether the whole blueprint comes before the first data chunk (a viewer then shows the
    /// recording's layout from its first message, not its default grid until the blueprint
    /// arrives).
    pub blueprint_first: bool,
    /// Messages decoded.
    pub messages: usize,
}

/// The viewer layout a recording declares, decoded from its blueprint store, with the names the
/// viewer shows.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecordingLayout {
    /// The application id (the viewer's left panel groups recordings by it).
    pub application_id: String,
    /// The recording's name (`RecordingInfo:name`), `None` when it was never set.
    pub recording_name: Option<String>,
    /// The tabs of the root container, in order.
    pub tabs: Vec<TabLayout>,
    /// The series label each entity logs (`SeriesLines:names`), by entity path.
    pub series_labels: BTreeMap<String, String>,
}

/// One tab of a recording's blueprint.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TabLayout {
    /// The tab's title (`ContainerBlueprint:display_name`); `None` shows as "Grid container".
    pub name: Option<String>,
    /// Its views, in order.
    pub views: Vec<ViewLayout>,
}

/// One view of a tab.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ViewLayout {
    /// The view's title.
    pub name: Option<String>,
    /// The view class (`TimeSeries`).
    pub class: String,
    /// The entity path it is rooted at.
    pub origin: String,
    /// Its query expressions (`+ /path`).
    pub contents: Vec<String>,
}

impl ViewLayout {
    /// Entity paths the view includes (its `+ /path` expressions, without the sign and slash).
    pub fn included(&self) -> Vec<&str> {
        self.contents
            .iter()
            .filter_map(|q| q.trim().strip_prefix('+'))
            .map(|p| p.trim().trim_start_matches('/'))
            .collect()
    }
}

/// The unit in a series label such as `acceleration [m/s²]`.
pub fn unit_of_label(label: &str) -> Option<&str> {
    let open = label.rfind('[')?;
    label[open + 1..].strip_suffix(']')
}

/// One plot of a run's tab: the series of one group that share one unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ViewSpec {
    /// Plot title, `group [unit]`.
    pub name: String,
    /// Entity path the view is rooted at (`<run>/<group>`).
    pub origin: String,
    /// Entity paths shown.
    pub paths: Vec<String>,
}

/// The plots of one run: one per (group, unit), in logging order, so no plot mixes units (an
/// acceleration in m/s² beside a displacement in m would flatten one of them; a current in A
/// beside a force in N likewise).
pub fn views_of(entity: &str, series: &[(String, String)]) -> Vec<ViewSpec> {
    let mut views: Vec<ViewSpec> = Vec::new();
    for (name, unit) in series {
        let group = name.rsplit_once('/').map_or("", |(g, _)| g);
        let title = if group.is_empty() { format!("{entity} [{unit}]") } else { format!("{group} [{unit}]") };
        let path = format!("{entity}/{name}");
        match views.iter_mut().find(|v| v.name == title) {
            Some(v) => v.paths.push(path),
            None => views.push(ViewSpec {
                name: title,
                origin: format!("{entity}/{group}").trim_end_matches('/').to_owned(),
                paths: vec![path],
            }),
        }
    }
    views
}

#[cfg(feature = "rerun")]
mod imp {
    use super::*;
    use rerun::blueprint::{Blueprint, BlueprintActivation, ContainerLike, Grid, Tabs, TimeSeriesView};

    /// Writes traces to a `.rrd` file.
    pub struct RrdWriter {
        rec: Option<rerun::RecordingStream>,
        tmp: PathBuf,
        dest: PathBuf,
        /// Run entity → its plots (one per group and unit), in logging order.
        layout: Vec<(String, Vec<ViewSpec>)>,
        error: Option<TraceError>,
        decimate: usize,
        /// Streaming to a viewer too: flushes are bounded in time (a viewer that went away
        /// must not hang the run; the file is complete either way).
        live: bool,
        /// Application and recording ids (the blueprint is written by a second stream of the
        /// same recording).
        application_id: rerun::ApplicationId,
        recording_id: String,
    }

    impl RrdWriter {
        /// Starts a recording that will be moved to `dest` by [`Self::finish`]. `decimate`
        /// keeps every n-th sample (1: all).
        ///
        /// # Errors
        /// The temporary file cannot be created.
        pub fn create(dest: &Path, application_id: &str, decimate: usize) -> Result<Self> {
            Self::create_live(dest, application_id, decimate, None)
        }

        /// As [`Self::create`], and also streams every run to a viewer as soon as it is
        /// computed (`live`): the file and the viewer receive the same messages.
        ///
        /// # Errors
        /// The temporary file cannot be created, the URL is not a rerun proxy URL, or the
        /// viewer cannot be spawned.
        pub fn create_live(dest: &Path, application_id: &str, decimate: usize, live: Option<&Live>) -> Result<Self> {
            let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "trace.rrd".into());
            let werr = |m: String| TraceError::Write { path: dest.display().to_string(), message: m };
            let tmp = mrlab_core::temp_path(dest).map_err(|e| werr(e.to_string()))?;
            let app = rerun::ApplicationId::try_new(application_id).map_err(|e| werr(e.to_string()))?;
            let recording_id = format!("{application_id}-{name}");
            let builder = rerun::RecordingStreamBuilder::new(app.clone())
                .recording_id(recording_id.clone())
                .recording_name(name.trim_end_matches(".rrd"))
                // setting the recording id turns the properties chunk off (rerun assumes another
                // process sends it); without it the viewer lists the recording as <unknown>
                .send_properties(true);
            let rec = match live {
                None => builder.save(&tmp).map_err(|e| werr(e.to_string()))?,
                Some(l) => {
                    let url = match l {
                        Live::Connect(u) => u.clone(),
                        Live::Spawn => {
                            let opts = rerun::SpawnOptions::default();
                            rerun::spawn(&opts).map_err(|e| {
                                werr(format!(
                                    "cannot start a rerun viewer (is `rerun` on \
                                PATH? `cargo install rerun-cli --version 0.36.3`): {e}"
                                ))
                            })?;
                            format!("rerun+http://{}/proxy", opts.connect_addr())
                        }
                    };
                    let uri: rerun::external::re_uri::ProxyUri = url.parse().map_err(|e| TraceError::Write {
                        path: url.clone(),
                        message: format!("not a rerun viewer URL (expected e.g. {DEFAULT_VIEWER_URL}): {e}"),
                    })?;
                    let file = rerun::sink::FileSink::new(&tmp).map_err(|e| werr(e.to_string()))?;
                    builder.set_sinks((file, rerun::sink::GrpcSink::new(uri))).map_err(|e| werr(e.to_string()))?
                }
            };
            Ok(Self {
                rec: Some(rec),
                tmp,
                dest: dest.to_path_buf(),
                layout: Vec::new(),
                error: None,
                decimate: decimate.max(1),
                live: live.is_some(),
                application_id: app,
                recording_id,
            })
        }

        /// Writes one run.
        ///
        /// # Errors
        /// A rerun serialisation failure.
        pub fn write(&mut self, trace: &TraceSet) -> Result<()> {
            let Some(rec) = &self.rec else {
                return Err(TraceError::Write {
                    path: self.dest.display().to_string(),
                    message: "recording already finished".into(),
                });
            };
            let t = trace.decimated(self.decimate);
            let werr = |e: &dyn std::fmt::Display| TraceError::Write {
                path: self.dest.display().to_string(),
                message: e.to_string(),
            };
            for s in &t.series {
                let path = format!("{}/{}", t.entity, s.name);
                let times = rerun::TimeColumn::new_duration_secs(
                    "time",
                    (0..s.values.len()).map(|k| t.t0_s + t.dt_s * k as f64),
                );
                let cols =
                    rerun::Scalars::new(s.values.iter().copied()).columns_of_unit_batches().map_err(|e| werr(&e))?;
                rec.send_columns(path.as_str(), [times], cols).map_err(|e| werr(&e))?;
                let label = format!("{} [{}]", s.name.rsplit('/').next().unwrap_or(&s.name), s.unit);
                rec.log_static(path.as_str(), &rerun::SeriesLines::new().with_names([label])).map_err(|e| werr(&e))?;
            }
            let series: Vec<(String, String)> = t.series.iter().map(|s| (s.name.clone(), s.unit.to_owned())).collect();
            self.layout.push((t.entity.clone(), views_of(&t.entity, &series)));
            Ok(())
        }

        /// Sends the blueprint, flushes and moves the recording into place.
        ///
        /// # Errors
        /// An earlier write error, a flush failure or a failed rename.
        pub fn finish(mut self) -> Result<PathBuf> {
            if let Some(e) = self.error.take() {
                return Err(e);
            }
            let dest = self.dest.clone();
            let werr = |e: &dyn std::fmt::Display| TraceError::Write {
                path: dest.display().to_string(),
                message: e.to_string(),
            };
            let Some(rec) = self.rec.take() else { return Err(werr(&"recording already finished")) };
            let blueprint = || {
                let tabs: Vec<ContainerLike> = self
                    .layout
                    .iter()
                    .map(|(entity, specs)| {
                        let views: Vec<ContainerLike> = specs
                            .iter()
                            .map(|v| {
                                TimeSeriesView::new(v.name.clone())
                                    .with_origin(v.origin.clone())
                                    .with_contents(v.paths.iter().map(|p| format!("+ /{p}")))
                                    .into()
                            })
                            .collect();
                        // the tab is named after its run: vehicle / road / controller
                        Grid::new(views).with_name(entity.clone()).into()
                    })
                    .collect();
                Blueprint::new(Tabs::new(tabs))
            };
            if self.live {
                // the viewer receives the blueprint now; the file gets it at its start below
                if let Err(e) = blueprint().send(&rec, BlueprintActivation::default()) {
                    drop(rec);
                    let _ = std::fs::remove_file(&self.tmp);
                    return Err(werr(&e));
                }
                // the file sink flushes first; a viewer that does not answer within the bound
                // loses the tail of the stream, not the file
                let _ = rec.flush_with_timeout(std::time::Duration::from_secs(5));
            } else if let Err(e) = rec.flush_blocking() {
                drop(rec);
                let _ = std::fs::remove_file(&self.tmp);
                return Err(werr(&e));
            }
            drop(rec);
            // the blueprint goes first in the file: a viewer opening it shows mrlab's tabs from
            // the first chunk instead of its default grid until the blueprint arrives (a second
            // stream of the same recording writes it, then both are re-encoded as one stream)
            let bp_tmp = self.side_file("bp");
            let merged = self.side_file("merged");
            let result = (|| {
                let bp = rerun::RecordingStreamBuilder::new(self.application_id.clone())
                    .recording_id(self.recording_id.clone())
                    .save(&bp_tmp)
                    .map_err(|e| werr(&e))?;
                blueprint().send(&bp, BlueprintActivation::default()).map_err(|e| werr(&e))?;
                bp.flush_blocking().map_err(|e| werr(&e))?;
                drop(bp);
                merge_blueprint_first(&bp_tmp, &self.tmp, &merged).map_err(|e| werr(&e))?;
                std::fs::rename(&merged, &dest).map_err(|e| werr(&e))
            })();
            for f in [&bp_tmp, &merged, &self.tmp] {
                let _ = std::fs::remove_file(f);
            }
            result.map(|()| dest)
        }

        /// A temporary beside the recording's own (`.NAME.PID.tmp.bp`).
        fn side_file(&self, ext: &str) -> PathBuf {
            let mut p = self.tmp.clone().into_os_string();
            p.push(format!(".{ext}"));
            PathBuf::from(p)
        }
    }

    /// Writes `out` as one rrd stream: the blueprint store's messages of `blueprint` first, then
    /// every message of `data`; the footer (the stream's index) covers both.
    fn merge_blueprint_first(blueprint: &Path, data: &Path, out: &Path) -> std::result::Result<(), String> {
        use std::io::Write as _;
        let open = |p: &Path| -> std::result::Result<_, String> {
            let f = std::fs::File::open(p).map_err(|e| format!("{}: {e}", p.display()))?;
            re_log_encoding::Decoder::<rerun::log::LogMsg>::decode_eager(std::io::BufReader::new(f))
                .map_err(|e| format!("{}: {e}", p.display()))
        };
        let file = std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
        let mut enc = re_log_encoding::Encoder::new_eager(
            rerun::external::re_build_info::CrateVersion::LOCAL,
            re_log_encoding::EncodingOptions::PROTOBUF_COMPRESSED,
            std::io::BufWriter::new(file),
        )
        .map_err(|e| e.to_string())?;
        for msg in open(blueprint)? {
            let msg = msg.map_err(|e| e.to_string())?;
            // the second stream announces the recording too: only its blueprint is taken
            if msg.store_id().kind() == rerun::StoreKind::Blueprint {
                enc.append(&msg).map_err(|e| e.to_string())?;
            }
        }
        for msg in open(data)? {
            let msg = msg.map_err(|e| e.to_string())?;
            // a live run sent the blueprint to its viewer at the end: the file has it first
            if msg.store_id().kind() != rerun::StoreKind::Blueprint {
                enc.append(&msg).map_err(|e| e.to_string())?;
            }
        }
        enc.finish().map_err(|e| e.to_string())?;
        let mut w = enc.into_inner().map_err(|e| e.to_string())?;
        w.flush().map_err(|e| e.to_string())?;
        w.into_inner().map_err(|e| e.to_string())?.sync_all().map_err(|e| e.to_string())
    }

    impl Drop for RrdWriter {
        fn drop(&mut self) {
            if let Some(rec) = self.rec.take() {
                // not finished: never leave a partial recording behind
                let _ = rec.flush_blocking();
                drop(rec);
                let _ = std::fs::remove_file(&self.tmp);
            }
        }
    }

    impl TraceObserver for RrdWriter {
        fn wants_traces(&self) -> bool {
            true
        }
        fn on_trace(&mut self, trace: &TraceSet) {
            if self.error.is_none()
                && let Err(e) = self.write(trace)
            {
                self.error = Some(e);
            }
        }
    }

    /// Decodes a recording with rerun's decoder: samples per entity path on the `time`
    /// timeline, and whether a blueprint is present.
    ///
    /// # Errors
    /// Unreadable or undecodable file.
    pub fn read_summary(path: &Path) -> Result<RecordingSummary> {
        let rerr =
            |e: &dyn std::fmt::Display| TraceError::Read { path: path.display().to_string(), message: e.to_string() };
        let f = std::fs::File::open(path).map_err(|e| rerr(&e))?;
        let dec = re_log_encoding::Decoder::<rerun::log::LogMsg>::decode_eager(std::io::BufReader::new(f))
            .map_err(|e| rerr(&e))?;
        let mut out = RecordingSummary::default();
        let mut data_seen = false;
        let mut blueprint_after_data = false;
        for msg in dec {
            let msg = msg.map_err(|e| rerr(&e))?;
            out.messages += 1;
            if let rerun::log::LogMsg::ArrowMsg(store, arrow) = &msg {
                if store.kind() == rerun::StoreKind::Blueprint {
                    out.has_blueprint = true;
                    blueprint_after_data |= data_seen;
                    continue;
                }
                data_seen = true;
                let chunk = rerun::log::Chunk::from_arrow_msg(arrow).map_err(|e| rerr(&e))?;
                if chunk.timelines().keys().any(|k| k.as_str() == "time") {
                    *out.samples
                        .entry(chunk.entity_path().to_string().trim_start_matches('/').to_owned())
                        .or_default() += chunk.num_rows();
                }
            }
        }
        out.blueprint_first = out.has_blueprint && !blueprint_after_data;
        Ok(out)
    }
    /// The strings of each row of a component column (Utf8 components such as names, entity
    /// paths and query expressions); other types give nothing.
    fn strings(list: &rerun::external::arrow::array::ListArray) -> Vec<Vec<String>> {
        use rerun::external::arrow::array::{Array, LargeStringArray, StringArray};
        (0..list.len())
            .map(|i| {
                if list.is_null(i) {
                    return Vec::new();
                }
                let v = list.value(i);
                if let Some(a) = v.as_any().downcast_ref::<StringArray>() {
                    (0..a.len()).filter(|&j| !a.is_null(j)).map(|j| a.value(j).to_owned()).collect()
                } else if let Some(a) = v.as_any().downcast_ref::<LargeStringArray>() {
                    (0..a.len()).filter(|&j| !a.is_null(j)).map(|j| a.value(j).to_owned()).collect()
                } else {
                    Vec::new()
                }
            })
            .collect()
    }

    /// Decodes a recording's blueprint: the tabs of its root container with their views, the
    /// recording's application id and name, and the label every series logs, so a test can
    /// check what the viewer will show without starting it.
    ///
    /// # Errors
    /// Unreadable or undecodable file, or a blueprint whose containers form no single root.
    pub fn read_layout(path: &Path) -> Result<RecordingLayout> {
        let rerr =
            |e: &dyn std::fmt::Display| TraceError::Read { path: path.display().to_string(), message: e.to_string() };
        let f = std::fs::File::open(path).map_err(|e| rerr(&e))?;
        let dec = re_log_encoding::Decoder::<rerun::log::LogMsg>::decode_eager(std::io::BufReader::new(f))
            .map_err(|e| rerr(&e))?;
        let mut out = RecordingLayout::default();
        // blueprint entity path → component → the strings of its latest row
        let mut bp: BTreeMap<String, BTreeMap<String, Vec<String>>> = BTreeMap::new();
        for msg in dec {
            let msg = msg.map_err(|e| rerr(&e))?;
            let rerun::log::LogMsg::ArrowMsg(store, arrow) = &msg else { continue };
            let chunk = rerun::log::Chunk::from_arrow_msg(arrow).map_err(|e| rerr(&e))?;
            let entity = chunk.entity_path().to_string().trim_start_matches('/').to_owned();
            for col in chunk.components().0.values() {
                let component = col.descriptor.component.as_str().to_owned();
                let Some(last) = strings(&col.list_array).into_iter().rev().find(|v| !v.is_empty()) else { continue };
                if store.kind() == rerun::StoreKind::Blueprint {
                    bp.entry(entity.clone()).or_default().insert(component, last);
                } else {
                    if out.application_id.is_empty() {
                        out.application_id = store.application_id().to_string();
                    }
                    match component.as_str() {
                        "RecordingInfo:name" => out.recording_name = last.into_iter().next(),
                        "SeriesLines:names" => {
                            out.series_labels.insert(entity.clone(), last.join(", "));
                        }
                        _ => {}
                    }
                }
            }
        }
        let get = |e: &str, c: &str| bp.get(e).and_then(|m| m.get(c));
        let containers: Vec<&String> = bp.keys().filter(|k| k.starts_with("container/")).collect();
        let referenced: std::collections::BTreeSet<String> = containers
            .iter()
            .filter_map(|c| get(c, "ContainerBlueprint:contents"))
            .flatten()
            .map(|p| p.trim_start_matches('/').to_owned())
            .collect();
        let roots: Vec<&&String> = containers.iter().filter(|c| !referenced.contains(c.as_str())).collect();
        let [root] = roots.as_slice() else {
            return Err(rerr(&format!("blueprint has {} root containers, expected one", roots.len())));
        };
        for tab in get(root, "ContainerBlueprint:contents").into_iter().flatten() {
            let tab = tab.trim_start_matches('/');
            let name = get(tab, "ContainerBlueprint:display_name").and_then(|v| v.first().cloned());
            let mut views = Vec::new();
            for v in get(tab, "ContainerBlueprint:contents").into_iter().flatten() {
                let v = v.trim_start_matches('/');
                let first = |c: &str| get(v, c).and_then(|x| x.first().cloned());
                views.push(ViewLayout {
                    name: first("ViewBlueprint:display_name"),
                    class: first("ViewBlueprint:class_identifier").unwrap_or_default(),
                    origin: first("ViewBlueprint:space_origin").unwrap_or_default().trim_start_matches('/').to_owned(),
                    contents: get(&format!("{v}/ViewContents"), "ViewContents:query").cloned().unwrap_or_default(),
                });
            }
            out.tabs.push(TabLayout { name, views });
        }
        Ok(out)
    }
}

#[cfg(feature = "rerun")]
pub use imp::{RrdWriter, read_layout, read_summary};

/// Without rerun support: a writer that refuses.
#[cfg(not(feature = "rerun"))]
#[derive(Debug)]
pub struct RrdWriter;

#[cfg(not(feature = "rerun"))]
impl RrdWriter {
    /// Always fails: no rerun support in this build.
    ///
    /// # Errors
    /// Always [`TraceError::Unsupported`].
    pub fn create(_dest: &Path, _application_id: &str, _decimate: usize) -> Result<Self> {
        Err(TraceError::Unsupported)
    }
    /// Always fails: no rerun support in this build.
    ///
    /// # Errors
    /// Always [`TraceError::Unsupported`].
    pub fn create_live(_dest: &Path, _application_id: &str, _decimate: usize, _live: Option<&Live>) -> Result<Self> {
        Err(TraceError::Unsupported)
    }
    /// Unreachable without rerun.
    ///
    /// # Errors
    /// Always [`TraceError::Unsupported`].
    pub fn write(&mut self, _trace: &TraceSet) -> Result<()> {
        Err(TraceError::Unsupported)
    }
    /// Unreachable without rerun.
    ///
    /// # Errors
    /// Always [`TraceError::Unsupported`].
    pub fn finish(self) -> Result<PathBuf> {
        Err(TraceError::Unsupported)
    }
}

#[cfg(not(feature = "rerun"))]
impl TraceObserver for RrdWriter {}

/// Without rerun support decoding is unavailable.
///
/// # Errors
/// Always [`TraceError::Unsupported`].
#[cfg(not(feature = "rerun"))]
pub fn read_layout(_path: &Path) -> Result<RecordingLayout> {
    Err(TraceError::Unsupported)
}

/// Without rerun support decoding is unavailable.
///
/// # Errors
/// Always [`TraceError::Unsupported`].
#[cfg(not(feature = "rerun"))]
pub fn read_summary(_path: &Path) -> Result<RecordingSummary> {
    Err(TraceError::Unsupported)
}

#[cfg(test)]
mod tests {
    use super::views_of;

    #[test]
    fn every_plot_holds_one_unit() {
        let s = |n: &str, u: &str| (n.to_owned(), u.to_owned());
        let series = [
            s("body/acc", "m/s²"),
            s("body/disp", "m"),
            s("damper/force", "N"),
            s("damper/current", "A"),
            s("body/vel", "m/s"),
            s("body/acc_weighted", "m/s²"),
        ];
        let v = views_of("quarter_car/B_25ms/fuzzy", &series);
        let names: Vec<&str> = v.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names, ["body [m/s²]", "body [m]", "damper [N]", "damper [A]", "body [m/s]"]);
        assert_eq!(v[0].paths, ["quarter_car/B_25ms/fuzzy/body/acc", "quarter_car/B_25ms/fuzzy/body/acc_weighted"]);
        assert_eq!(v[0].origin, "quarter_car/B_25ms/fuzzy/body");
    }
}
