//! `cargo xtask`: the command-line front of abp (a thin layer over `abp-experiment`).

fn main() -> anyhow::Result<()> {
    Ok(())
}
