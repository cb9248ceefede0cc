use std::path::Path;

/// Version information stamped into every report and results file.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RunInfo {
    /// `mrlab` crate version.
    pub mrlab_version: String,
    /// Git commit of the working tree (40 hex digits), or `unknown` outside a git checkout.
    pub git_commit: String,
}

impl RunInfo {
    /// Reads the git commit of the repository containing `start` by walking up to `.git`
    /// (no git binary needed). Falls back to `MRLAB_GIT_COMMIT` when set.
    pub fn detect(start: &Path) -> Self {
        let git_commit = std::env::var("MRLAB_GIT_COMMIT").ok().filter(|s| !s.is_empty()).or_else(|| git_head(start)).unwrap_or_else(|| "unknown".to_owned());
        Self { mrlab_version: env!("CARGO_PKG_VERSION").to_owned(), git_commit }
    }
}

fn git_head(start: &Path) -> Option<String> {
    let start = std::fs::canonicalize(start).ok()?;
    let mut dir: Option<&Path> = Some(start.as_path());
    while let Some(d) = dir {
        let git = d.join(".git");
        if git.is_dir() {
            let head = std::fs::read_to_string(git.join("HEAD")).ok()?;
            let head = head.trim();
            if let Some(r) = head.strip_prefix("ref: ") {
                if let Ok(s) = std::fs::read_to_string(git.join(r)) {
                    return Some(s.trim().to_owned());
                }
                let packed = std::fs::read_to_string(git.join("packed-refs")).ok()?;
                return packed.lines().find_map(|l| {
                    let (sha, name) = l.split_once(' ')?;
                    (name == r).then(|| sha.to_owned())
                });
            }
            return Some(head.to_owned());
        }
        dir = d.parent();
    }
    None
}
