//! Why a service process could not start or had to stop. Each cause keeps its own
//! type (and message); the command line prints it as `sidestep: <message>`.

use crate::control::{SetupError, WorkspaceError};
use crate::gait::GaitError;
use crate::ipc::IpcError;
use crate::msg::JointRangesError;

/// A service's setup or loop failure.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// The controller model could not be built from the config.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The tick's workspace could not be allocated.
    #[error(transparent)]
    Workspace(#[from] WorkspaceError),
    /// iceoryx2 refused a node, service or port.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The gait generator refused a scenario.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// The joint ranges accepted on the wire are inconsistent.
    #[error(transparent)]
    JointRanges(#[from] JointRangesError),
    /// A scenario file could not be loaded (boxed: the loader owns its error type).
    #[error(transparent)]
    Scenario(Box<dyn std::error::Error + Send + Sync>),
    /// An output file (the gait's `--log`) could not be written.
    #[error("{}: {reason}", path.display())]
    Output {
        path: std::path::PathBuf,
        reason: String,
    },
    /// The Python environment of a simulator HAL could not be set up.
    #[error(transparent)]
    PythonEnv(#[from] super::python_env::PythonEnvError),
}
