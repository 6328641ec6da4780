//! Getting a dataset ready to replay: resolve (and build, for the embedded
//! recipes) the folder, read and check it, train the measurement model on the
//! training split and precompute the likelihood rows of the test split.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use abp_core::ContactSet;
use abp_data::{Dataset, Split, TapDtype};
use abp_model::{HistogramModel, HistogramParams};
use abp_sim::{Recipe, ReplayIndex};

use crate::likelihood_table::LikelihoodTable;
use crate::montecarlo::ReplaySetup;
use crate::source::DatasetSource;
use crate::{ExperimentError, Result};

/// Folder where builtin datasets are built (`<workspace>/datasets/build/<name>`).
pub fn builtin_dir(datasets_root: &Path, name: &str) -> PathBuf {
    datasets_root.join("build").join(name)
}

/// Resolves a dataset source to a folder, building an embedded recipe when its folder
/// is missing or was built from a different recipe (its `recipe.ron` record differs,
/// for example after an update of the embedded recipe).
pub fn resolve_dataset(source: &DatasetSource, datasets_root: &Path) -> Result<PathBuf> {
    match source {
        DatasetSource::Dir(dir) => Ok(dir.clone()),
        DatasetSource::Builtin(name) => {
            let dir = builtin_dir(datasets_root, name);
            let recipe = Recipe::builtin(name)?;
            if !recipe.is_built_in(&dir) {
                if dir.join(abp_data::MANIFEST_FILE).exists() {
                    tracing::info!(dataset = %name, dir = %dir.display(), "rebuilding dataset: it was built from another recipe");
                } else {
                    tracing::info!(dataset = %name, dir = %dir.display(), "building dataset from its embedded recipe");
                }
                recipe.ensure_built(&dir, TapDtype::F32)?;
            }
            Ok(dir)
        }
    }
}

/// A dataset ready for replay Monte Carlo.
#[derive(Debug)]
pub struct Prepared {
    /// Dataset folder.
    pub dir: PathBuf,
    /// The training split (the test split is the replayed one: `setup.index.set()`).
    pub train: ContactSet,
    /// Content checksum of the dataset folder.
    pub checksum: String,
    /// Model trained on the training split.
    pub model: HistogramModel,
    /// Shared replay state over the test split.
    pub setup: ReplaySetup,
    /// Seconds spent reading, training and computing likelihoods.
    pub seconds: f64,
    /// Where those seconds went: (step, seconds) in order.
    pub phases: Vec<(&'static str, f64)>,
}

/// Reads `dir`, checks the test split has every class, trains the model and
/// computes the test split's likelihood rows.
pub fn prepare_replay(dir: &Path, model: &HistogramParams) -> Result<Prepared> {
    let start = Instant::now();
    let mut phases = Vec::new();
    let mut lap = Instant::now();
    let mut mark = |what: &'static str| {
        phases.push((what, lap.elapsed().as_secs_f64()));
        lap = Instant::now();
    };
    let params = model.check()?;
    // The checksum reads the files a second time, on a thread of its own, while the
    // splits are read, the model is trained and the table is computed (it fills the
    // core the single-threaded steps leave idle). Errors come in the order of a
    // sequential run: the read's, then the checksum's, then the later steps'.
    // The model is trained on the training split while the test split is still being
    // read (`Dataset::read_with`); its errors come after the read's and the test
    // split's class check, as in a sequential run.
    let (prepared, checksum) = std::thread::scope(|scope| -> Result<_> {
        let checksum = scope.spawn(|| abp_data::checksum(dir));
        let (dataset, model) = Dataset::read_with(dir, |space, train| {
            HistogramModel::train(space, train, &params)
        })?;
        mark("read dataset + train model (overlapped; checksum on its own thread)");
        require_test_classes(&dataset, dir)?;
        let prepared = model
            .map_err(ExperimentError::from)
            .and_then(|model| tabulate(dataset, model, &mut mark));
        let checksum = checksum
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))?;
        mark("dataset checksum (waited for)");
        Ok((prepared?, checksum))
    })?;
    let (train, model, setup) = prepared;
    Ok(Prepared {
        dir: dir.to_path_buf(),
        train,
        checksum,
        model,
        setup,
        seconds: start.elapsed().as_secs_f64(),
        phases,
    })
}

/// Builds the replay state over the test split of `dataset` (its likelihood table
/// under `model` and its index), timing each step with `mark`.
fn tabulate(
    dataset: Dataset,
    model: HistogramModel,
    mark: &mut impl FnMut(&'static str),
) -> Result<(ContactSet, HistogramModel, ReplaySetup)> {
    // The likelihood matrix and its exponentiated table in one fused pass.
    let table = LikelihoodTable::from_model(&model, &dataset.test)?;
    mark("likelihood matrix + table (fused)");
    // The test split moves into the replay index (no copy).
    let Dataset {
        space, train, test, ..
    } = dataset;
    let setup = ReplaySetup {
        space: space.clone(),
        index: Arc::new(ReplayIndex::new(space, Arc::new(test))?),
        table: Arc::new(table),
        predictor: None,
    };
    mark("replay index");
    Ok((train, model, setup))
}

/// Errors naming the first class of `dataset` (read from `dir`) that has no test
/// contact: a replayed trial of that class would have nothing to draw.
pub(crate) fn require_test_classes(dataset: &Dataset, dir: &Path) -> Result<()> {
    let missing = dataset.missing_classes(Split::Test);
    match missing.first() {
        Some(first) => Err(ExperimentError::MissingClasses {
            dataset: dir.to_path_buf(),
            split: "test",
            count: missing.len(),
            example: dataset.describe_class(*first),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_built_in_data_set_is_rebuilt_when_its_recipe_record_differs() {
        let root = tempfile::tempdir().unwrap();
        let source = DatasetSource::Builtin("hand-6".into());
        let dir = resolve_dataset(&source, root.path()).unwrap();
        let record = dir.join(abp_sim::RECIPE_FILE);
        let built = std::fs::read_to_string(&record).unwrap();
        let checksum = abp_data::checksum(&dir).unwrap();
        // A folder built from another recipe (here: a record edited by hand) is rebuilt.
        std::fs::write(&record, "(stale)").unwrap();
        assert_eq!(resolve_dataset(&source, root.path()).unwrap(), dir);
        assert_eq!(std::fs::read_to_string(&record).unwrap(), built);
        assert_eq!(abp_data::checksum(&dir).unwrap(), checksum);
        // An up-to-date folder is left alone.
        let modified = std::fs::metadata(dir.join(abp_data::MANIFEST_FILE))
            .unwrap()
            .modified()
            .unwrap();
        resolve_dataset(&source, root.path()).unwrap();
        let again = std::fs::metadata(dir.join(abp_data::MANIFEST_FILE))
            .unwrap()
            .modified()
            .unwrap();
        assert_eq!(modified, again);
    }
}
