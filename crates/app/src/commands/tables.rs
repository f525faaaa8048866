//! `proxygi tables --json`: the tables the GPU samples and the derived constants.

use crate::cli::TablesArgs;

pub fn run(_args: &TablesArgs) -> anyhow::Result<()> {
    let doc = proxygi_tables::tables_json(&proxygi_tables::TableSpec::default());
    println!("{}", serde_json::to_string_pretty(&doc)?);
    Ok(())
}
