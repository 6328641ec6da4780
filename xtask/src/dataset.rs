//! `cargo xtask dataset info|build`.

use std::path::PathBuf;

use abp_data::TapDtype;
use abp_experiment::dataset_report::{DatasetReportOptions, write_dataset_report};
use abp_model::HistogramParams;
use abp_sim::Recipe;
use anyhow::bail;

use crate::cli::{DatasetArgs, DatasetCommand};
use crate::likelihood::model_params;
use crate::workspace_root;

pub(crate) fn run(args: DatasetArgs) -> anyhow::Result<()> {
    match args.command {
        DatasetCommand::Import {
            dir,
            spec,
            out,
            force,
            name,
            pattern,
            rate,
            axes,
            identity,
            test_from,
            test_fraction,
            split_seed,
            sensor,
            description,
        } => {
            let flags = abp_experiment::import::ImportArgs {
                name,
                pattern,
                rate_hz: rate,
                axes,
                identity,
                test_from,
                test_fraction,
                split_seed,
                sensor,
                description,
            };
            let (parsed, spec) = match spec {
                Some(file) if flags.any() => bail!(
                    "give the import spec either as --spec {} or as flags (--name, --pattern, --axis, ...), not both",
                    file.display()
                ),
                Some(file) => (abp_experiment::import::ImportSpec::read(&file)?, file),
                None => (flags.spec()?, PathBuf::from("the command line")),
            };
            let s = abp_experiment::import::import_dataset(&dir, &parsed, &spec, &out, force)?;
            println!(
                "imported {} training and {} test recordings ({} samples x {} channels) into {}",
                s.train,
                s.test,
                s.shape.0,
                s.shape.1,
                out.display()
            );
            Ok(())
        }
        DatasetCommand::Info { dir } => {
            let report = abp_data::inspect(&dir);
            print!("{report}");
            if !report.is_ok() {
                bail!(
                    "{} problem(s) found in {}",
                    report.problem_count(),
                    dir.display()
                );
            }
            Ok(())
        }
        DatasetCommand::Report {
            dir,
            out,
            identity,
            summary,
            model,
        } => {
            let manifest = abp_data::Manifest::read(&dir)?;
            let identity = match identity {
                None => 0,
                Some(label) => manifest
                    .identity
                    .labels
                    .iter()
                    .position(|l| *l == label)
                    .ok_or_else(|| {
                        anyhow::anyhow!(
                            "--identity {label:?} is not one of {:?}",
                            manifest.identity.labels
                        )
                    })?,
            };
            let options = DatasetReportOptions {
                identity,
                summary: summary
                    .parse()
                    .map_err(|e| anyhow::anyhow!("--summary: {e}"))?,
                model: model_params(HistogramParams::default(), &model),
            };
            let out = out.unwrap_or_else(|| dir.join("report"));
            let report = write_dataset_report(&dir, &out, &options)?;
            print!("{report}");
            println!(
                "report: {}",
                out.join(abp_experiment::dataset_report::REPORT_HTML)
                    .display()
            );
            Ok(())
        }
        DatasetCommand::Build {
            name,
            all,
            out,
            force,
        } => {
            let names: Vec<String> = match (name, all) {
                (Some(n), false) => vec![n],
                (None, true) => Recipe::builtin_names()
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
                _ => bail!("give one recipe name (or file), or --all"),
            };
            if names.len() > 1 && out.is_some() {
                bail!("--out takes one dataset; with --all datasets go to datasets/build/<name>");
            }
            for n in names {
                let path = PathBuf::from(&n);
                let (recipe, stem) = if path.extension().is_some_and(|e| e == "ron") {
                    let stem = path
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_else(|| n.clone());
                    (Recipe::from_path(&path)?, stem)
                } else {
                    (Recipe::builtin(&n)?, n.clone())
                };
                let dir = out.clone().unwrap_or_else(|| {
                    abp_experiment::builtin_dir(&workspace_root().join("datasets"), &stem)
                });
                // The folder rule of abp_experiment::output: a dataset folder is rebuilt,
                // anything else (a sweep, user files) is refused unless --force moves it aside.
                let lock = abp_experiment::output::claim_dataset_output(&dir, force)?;
                let start = std::time::Instant::now();
                let dataset = recipe.build_into(&dir, TapDtype::F32)?;
                drop(lock);
                println!(
                    "built {stem}: {} train + {} test contacts, {} joint classes -> {} ({:.1} s)",
                    dataset.train.len(),
                    dataset.test.len(),
                    dataset.space.len(),
                    dir.display(),
                    start.elapsed().as_secs_f64()
                );
            }
            Ok(())
        }
    }
}
