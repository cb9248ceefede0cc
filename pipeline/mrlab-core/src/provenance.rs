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
        let git_commit = std::env::var("MRLAB_GIT_COMMIT")
            .ok()
            .filter(|s| !s.is_empty())
            .or_else(|| git_head(start))
            .unwrap_or_else(|| "unknown".to_owned());
        Self { mrlab_version: env!("CARGO_PKG_VERSION").to_owned(), git_commit }
    }
}

fn git_head(start: &Path) -> Option<String> {
    let start = std::fs::canonicalize(start).ok()?;
    let mut dir: Option<&Path> = Some(start.as_path());
    while let Some(d) = dir {
        let dot_git = d.join(".git");
        // a checkout (`.git/`) or a linked worktree or submodule (`.git` file: `gitdir: PATH`,
        // whose refs live in the common directory it names)
        let git = if dot_git.is_dir() {
            Some(dot_git)
        } else if dot_git.is_file() {
            let text = std::fs::read_to_string(&dot_git).ok()?;
            let p = std::path::PathBuf::from(text.trim().strip_prefix("gitdir:")?.trim());
            Some(if p.is_absolute() { p } else { d.join(p) })
        } else {
            None
        };
        if let Some(git) = git {
            let common = match std::fs::read_to_string(git.join("commondir")) {
                Ok(c) => {
                    let c = std::path::PathBuf::from(c.trim());
                    if c.is_absolute() { c } else { git.join(c) }
                }
                Err(_) => git.clone(),
            };
            let head = std::fs::read_to_string(git.join("HEAD")).ok()?;
            let head = head.trim();
            if let Some(r) = head.strip_prefix("ref: ") {
                if let Ok(s) = std::fs::read_to_string(common.join(r)) {
                    return Some(s.trim().to_owned());
                }
                let packed = std::fs::read_to_string(common.join("packed-refs")).ok()?;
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

#[cfg(test)]
mod tests {
    use super::git_head;

    #[test]
    fn a_checkout_and_a_linked_worktree_both_name_their_commit() {
        let root = std::env::temp_dir().join(format!("mrlab-git-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let (main_sha, wt_sha) = ("1".repeat(40), "2".repeat(40));
        let git = root.join("main/.git");
        std::fs::create_dir_all(git.join("refs/heads")).unwrap();
        std::fs::write(git.join("HEAD"), "ref: refs/heads/main\n").unwrap();
        std::fs::write(git.join("refs/heads/main"), format!("{main_sha}\n")).unwrap();
        std::fs::write(git.join("refs/heads/feature"), format!("{wt_sha}\n")).unwrap();
        // `git worktree add ../wt feature`: a `.git` file, HEAD in the worktree's admin folder,
        // the branch in the common folder
        let admin = git.join("worktrees/wt");
        std::fs::create_dir_all(&admin).unwrap();
        std::fs::write(admin.join("HEAD"), "ref: refs/heads/feature\n").unwrap();
        std::fs::write(admin.join("commondir"), "../..\n").unwrap();
        std::fs::create_dir_all(root.join("wt/sub")).unwrap();
        std::fs::write(root.join("wt/.git"), format!("gitdir: {}\n", admin.display())).unwrap();
        assert_eq!(git_head(&root.join("main")), Some(main_sha));
        assert_eq!(git_head(&root.join("wt/sub")), Some(wt_sha));
        std::fs::remove_dir_all(&root).unwrap();
    }
}
