//! SROS2 security settings from the environment, as rcl reads them.
//!
//! - `ROS_SECURITY_ENABLE`: security is on only when it is exactly `true`.
//! - `ROS_SECURITY_STRATEGY`: `Enforce` (exactly) refuses to start without valid files;
//!   anything else is `Permissive`: a node whose enclave is missing or incomplete runs
//!   unsecured, with a warning.
//! - `ROS_SECURITY_KEYSTORE`: the keystore root; the enclave's files are in
//!   `<keystore>/enclaves/<enclave>/`.
//! - `ROS_SECURITY_ENCLAVE_OVERRIDE`: the enclave; by default the node's fully qualified
//!   name (`/mpc_controller`).
//!
//! [`resolve_security`] is pure (the environment is passed in) so it is unit-tested; the
//! runtime applies its answer when it creates the DDS context.

use std::path::{Component, Path, PathBuf};

use thiserror::Error;

/// `ROS_SECURITY_ENABLE`.
pub const ENV_ENABLE: &str = "ROS_SECURITY_ENABLE";
/// `ROS_SECURITY_STRATEGY`.
pub const ENV_STRATEGY: &str = "ROS_SECURITY_STRATEGY";
/// `ROS_SECURITY_KEYSTORE`.
pub const ENV_KEYSTORE: &str = "ROS_SECURITY_KEYSTORE";
/// `ROS_SECURITY_ENCLAVE_OVERRIDE`.
pub const ENV_ENCLAVE_OVERRIDE: &str = "ROS_SECURITY_ENCLAVE_OVERRIDE";

/// The files every enclave holds (the names rmw implementations look for).
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// What to do when security is enabled but the enclave's files are not usable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SecurityStrategy {
    /// Refuse to start.
    Enforce,
    /// Run unsecured, with a warning.
    Permissive,
}

/// The four variables, as read from the environment (unset → `None`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SecurityEnv {
    pub enable: Option<String>,
    pub strategy: Option<String>,
    pub keystore: Option<String>,
    pub enclave_override: Option<String>,
}

impl SecurityEnv {
    /// The process environment's values.
    pub fn from_process_env() -> Self {
        let var = |k| std::env::var(k).ok();
        Self {
            enable: var(ENV_ENABLE),
            strategy: var(ENV_STRATEGY),
            keystore: var(ENV_KEYSTORE),
            enclave_override: var(ENV_ENCLAVE_OVERRIDE),
        }
    }

    /// Is security asked for (`ROS_SECURITY_ENABLE=true`)?
    pub fn enabled(&self) -> bool {
        self.enable.as_deref() == Some("true")
    }

    /// The strategy (`Enforce` exactly, else permissive).
    pub fn strategy(&self) -> SecurityStrategy {
        if self.strategy.as_deref() == Some("Enforce") {
            SecurityStrategy::Enforce
        } else {
            SecurityStrategy::Permissive
        }
    }
}

/// Why an enclave cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum SecurityError {
    /// `ROS_SECURITY_KEYSTORE` is unset or empty.
    #[error("{ENV_ENABLE}=true but {ENV_KEYSTORE} is not set")]
    NoKeystore,
    /// The enclave name is not an absolute ROS name without `.`/`..` parts.
    #[error(
        "enclave `{0}` is not a valid enclave name (an absolute name such as /mpc_controller)"
    )]
    BadEnclave(String),
    /// The enclave's directory does not exist.
    #[error("enclave `{enclave}`: directory {} does not exist", dir.display())]
    NoEnclave { enclave: String, dir: PathBuf },
    /// One of [`ENCLAVE_FILES`] is missing or not a readable file.
    #[error("enclave `{enclave}`: {} is missing or not a readable file", file.display())]
    MissingFile { enclave: String, file: PathBuf },
    /// This build has no DDS security.
    #[error("{ENV_ENABLE}=true but this build has no DDS security")]
    NotBuilt,
    /// The DDS security plugins refused the files.
    #[error("enclave `{enclave}`: DDS security refused its files: {reason}")]
    Refused { enclave: String, reason: String },
}

/// What the node's DDS participant does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SecuritySettings {
    /// Security is not enabled.
    Off,
    /// Secured with the files of `dir` (all of [`ENCLAVE_FILES`] present).
    Enclave { enclave: String, dir: PathBuf },
    /// Enabled but unusable, and the strategy is permissive: run unsecured, warn with `why`.
    Unsecured { why: SecurityError },
}

/// The security settings of the node `node_fqn` under `env`. `Err` when security is enabled,
/// the strategy is `Enforce` and the enclave is not usable (the error names the file).
pub fn resolve_security(
    env: &SecurityEnv,
    node_fqn: &str,
) -> Result<SecuritySettings, SecurityError> {
    if !env.enabled() {
        return Ok(SecuritySettings::Off);
    }
    match enclave_dir(env, node_fqn) {
        Ok((enclave, dir)) => Ok(SecuritySettings::Enclave { enclave, dir }),
        Err(why) => on_failure(env.strategy(), why),
    }
}

/// Enforce → the error; Permissive → run unsecured with it as the warning.
pub fn on_failure(
    strategy: SecurityStrategy,
    why: SecurityError,
) -> Result<SecuritySettings, SecurityError> {
    match strategy {
        SecurityStrategy::Enforce => Err(why),
        SecurityStrategy::Permissive => Ok(SecuritySettings::Unsecured { why }),
    }
}

/// The enclave name and its checked directory.
fn enclave_dir(env: &SecurityEnv, node_fqn: &str) -> Result<(String, PathBuf), SecurityError> {
    let keystore = env
        .keystore
        .as_deref()
        .filter(|k| !k.is_empty())
        .ok_or(SecurityError::NoKeystore)?;
    let enclave = env
        .enclave_override
        .as_deref()
        .filter(|e| !e.is_empty())
        .unwrap_or(node_fqn)
        .to_string();
    let relative = enclave_relative_path(&enclave)?;
    let dir = Path::new(keystore).join("enclaves").join(relative);
    if !dir.is_dir() {
        return Err(SecurityError::NoEnclave { enclave, dir });
    }
    for f in ENCLAVE_FILES {
        let file = dir.join(f);
        if std::fs::File::open(&file).is_err() || !file.is_file() {
            return Err(SecurityError::MissingFile { enclave, file });
        }
    }
    Ok((enclave, dir))
}

/// `/a/b` → `a/b`; refuses relative names, empty parts, `.` and `..`.
fn enclave_relative_path(enclave: &str) -> Result<PathBuf, SecurityError> {
    let bad = || SecurityError::BadEnclave(enclave.to_string());
    let rest = enclave.strip_prefix('/').ok_or_else(bad)?;
    if rest.is_empty()
        || rest
            .split('/')
            .any(|p| p.is_empty() || p == "." || p == "..")
    {
        return Err(bad());
    }
    let path = PathBuf::from(rest);
    if path.components().all(|c| matches!(c, Component::Normal(_))) {
        Ok(path)
    } else {
        Err(bad())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A keystore in a fresh temporary directory with `enclaves` made complete.
    fn keystore(name: &str, enclaves: &[&str]) -> PathBuf {
        let root =
            std::env::temp_dir().join(format!("folla_security_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for e in enclaves {
            let dir = root.join("enclaves").join(e.trim_start_matches('/'));
            std::fs::create_dir_all(&dir).unwrap();
            for f in ENCLAVE_FILES {
                std::fs::write(dir.join(f), "x").unwrap();
            }
        }
        root
    }

    fn env(
        enable: &str,
        strategy: Option<&str>,
        ks: Option<&Path>,
        ov: Option<&str>,
    ) -> SecurityEnv {
        SecurityEnv {
            enable: Some(enable.into()),
            strategy: strategy.map(Into::into),
            keystore: ks.map(|k| k.display().to_string()),
            enclave_override: ov.map(Into::into),
        }
    }

    #[test]
    fn off_unless_exactly_true() {
        let ks = keystore("off", &[]);
        for v in ["", "1", "TRUE", "True", "yes", "false"] {
            let e = env(v, Some("Enforce"), Some(&ks), None);
            assert_eq!(
                resolve_security(&e, "/n").unwrap(),
                SecuritySettings::Off,
                "{v}"
            );
        }
        assert_eq!(
            resolve_security(&SecurityEnv::default(), "/n").unwrap(),
            SecuritySettings::Off
        );
    }

    #[test]
    fn enclave_defaults_to_the_node_name_and_can_be_overridden() {
        let ks = keystore("names", &["/mpc_controller", "/robot/other"]);
        let e = env("true", Some("Enforce"), Some(&ks), None);
        assert_eq!(
            resolve_security(&e, "/mpc_controller").unwrap(),
            SecuritySettings::Enclave {
                enclave: "/mpc_controller".into(),
                dir: ks.join("enclaves/mpc_controller"),
            }
        );
        let e = env("true", Some("Enforce"), Some(&ks), Some("/robot/other"));
        assert_eq!(
            resolve_security(&e, "/mpc_controller").unwrap(),
            SecuritySettings::Enclave {
                enclave: "/robot/other".into(),
                dir: ks.join("enclaves/robot/other"),
            }
        );
    }

    #[test]
    fn enforce_names_the_missing_file() {
        let ks = keystore("missing", &["/perception"]);
        std::fs::remove_file(ks.join("enclaves/perception/permissions.p7s")).unwrap();
        let e = env("true", Some("Enforce"), Some(&ks), None);
        let err = resolve_security(&e, "/perception").unwrap_err();
        assert!(
            matches!(&err, SecurityError::MissingFile { file, .. } if file.ends_with("perception/permissions.p7s")),
            "{err:?}"
        );
        assert!(err.to_string().contains("permissions.p7s"), "{err}");

        let err = resolve_security(&e, "/global_planner").unwrap_err();
        assert!(matches!(err, SecurityError::NoEnclave { .. }), "{err:?}");
        assert!(err.to_string().contains("global_planner"), "{err}");

        let no_ks = env("true", Some("Enforce"), None, None);
        assert_eq!(
            resolve_security(&no_ks, "/perception").unwrap_err(),
            SecurityError::NoKeystore
        );
    }

    #[test]
    fn permissive_runs_unsecured_with_the_reason() {
        let ks = keystore("permissive", &[]);
        for strategy in [None, Some("Permissive"), Some("enforce")] {
            let e = env("true", strategy, Some(&ks), None);
            match resolve_security(&e, "/perception").unwrap() {
                SecuritySettings::Unsecured {
                    why: SecurityError::NoEnclave { enclave, .. },
                } => assert_eq!(enclave, "/perception"),
                other => panic!("{strategy:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn bad_enclave_names() {
        let ks = keystore("bad", &["/a"]);
        for bad in ["a", "/", "/a/../a", "/./a", "//a", "/a/"] {
            let e = env("true", Some("Enforce"), Some(&ks), Some(bad));
            assert_eq!(
                resolve_security(&e, "/n").unwrap_err(),
                SecurityError::BadEnclave(bad.into()),
                "{bad}"
            );
        }
    }
}
