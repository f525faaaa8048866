//! The `proxygi` binary's library: the command line (`cli`), one module per subcommand
//! (`commands`) over the inspector (`proxygi-inspector`), the passes and the evaluation
//! (`proxygi-eval`), and the runtime folder.

pub mod cli;
pub mod commands;
pub mod runtime_dir;
