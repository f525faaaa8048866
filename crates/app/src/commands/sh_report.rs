//! `proxygi sh-report`: accuracy of the SH exponential methods against the reference exp*.

use crate::cli::ShReportArgs;

pub fn run(args: &ShReportArgs) -> anyhow::Result<()> {
    let report = proxygi_core::report::sh_report(args.seed);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{report}");
    }
    Ok(())
}
