//! Input files: knot files in JSON and CSV, read into curves with errors that name the place at fault.

pub mod knot_file;
