//! Tests of the monitor: exact counts over synthetic controller streams
//! (`counts`), the files it writes (`files`), and a run over real iceoryx2
//! shared memory (`ipc`).

mod counts;
mod files;
mod ipc;
mod stream;
