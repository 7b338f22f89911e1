//! The data set embedded in the binary: `data/emps_synthetic.csv`, made by `idim simulate`
//! (see `data/README.md` for the command, the seed and the truth).

use crate::dataset::Dataset;
use crate::error::Result;

/// Name under which the embedded data set is reported.
pub const NAME: &str = "embedded:emps_synthetic.csv";

const CSV: &str = include_str!("../data/emps_synthetic.csv");

/// Parses the embedded data set.
pub fn default_dataset() -> Result<Dataset> {
    Dataset::from_csv_str(NAME, CSV)
}
