//! The analyzer's CSV and Parquet readers, and the analysis of whatever they accept: valid
//! tables with up to two cells, rows or columns gone wrong (text in number
//! columns, NaN and infinities, empty cells, ragged rows, missing or repeated columns, list
//! columns of uneven length, nulls), and Parquet files with bytes flipped or cut off. Every
//! input gets a table or an error, never a panic; an accepted table holds only finite values
//! and analyses to a result or an error.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{Float32Builder, ListBuilder};
use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use coherence_analyze::{analyze, AnalyzeConfig, ColumnSpec, Table};
use coherence_som::SomParams;
use parquet::arrow::ArrowWriter;
use proptest::prelude::*;

/// A cell no number column should hold.
fn bad_cell() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "", "nan", "NaN", "inf", "-inf", "1e400", "abc", "\"1,5\"", " 3 ", "0x10", "1.0.0",
        ])
        .prop_map(str::to_string),
        "[ -~]{0,6}",
    ]
}

/// One thing wrong with an otherwise valid table.
#[derive(Debug, Clone)]
enum CsvFlaw {
    /// Cell (row, column) replaced.
    Cell(usize, usize, String),
    /// A row with one field too many (true) or too few.
    Ragged(usize, bool),
    /// A header name replaced.
    Header(usize, String),
}

fn csv_flaw() -> impl Strategy<Value = CsvFlaw> {
    prop_oneof![
        (any::<usize>(), any::<usize>(), bad_cell()).prop_map(|(r, c, v)| CsvFlaw::Cell(r, c, v)),
        (any::<usize>(), any::<bool>()).prop_map(|(r, more)| CsvFlaw::Ragged(r, more)),
        (any::<usize>(), "[a-z0-9]{0,3}").prop_map(|(c, n)| CsvFlaw::Header(c, n)),
    ]
}

#[derive(Debug, Clone)]
struct CsvCase {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    crlf: bool,
    bom: bool,
    spec: ColumnSpec,
}

impl CsvCase {
    fn text(&self) -> String {
        let nl = if self.crlf { "\r\n" } else { "\n" };
        let mut t = String::new();
        if self.bom {
            t.push('\u{feff}');
        }
        t.push_str(&self.header.join(","));
        t.push_str(nl);
        for r in &self.rows {
            t.push_str(&r.join(","));
            t.push_str(nl);
        }
        t
    }
}

fn csv_case() -> impl Strategy<Value = CsvCase> {
    (1usize..5, 1usize..3, 0usize..30).prop_flat_map(|(ns, na, nrows)| {
        let row = prop::collection::vec(-1000.0f64..1000.0, ns + na);
        (
            prop::collection::vec(row, nrows),
            any::<bool>(),
            any::<bool>(),
            prop::collection::vec(csv_flaw(), 0..3),
        )
            .prop_map(move |(values, crlf, bom, flaws)| {
                let mut header: Vec<String> = (0..ns).map(|i| format!("s{i}")).collect();
                header.extend((0..na).map(|i| format!("a{i}")));
                header.push("episode".into());
                let mut rows: Vec<Vec<String>> = values
                    .iter()
                    .enumerate()
                    .map(|(k, r)| {
                        let mut cells: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
                        cells.push(format!("{}", k / 7));
                        cells
                    })
                    .collect();
                for f in flaws {
                    match f {
                        CsvFlaw::Cell(r, c, v) if !rows.is_empty() => {
                            let n = rows.len();
                            let row = &mut rows[r % n];
                            let w = row.len();
                            row[c % w] = v;
                        }
                        CsvFlaw::Ragged(r, more) if !rows.is_empty() => {
                            let n = rows.len();
                            let row = &mut rows[r % n];
                            if more {
                                row.push("1".into());
                            } else {
                                row.pop();
                            }
                        }
                        CsvFlaw::Header(c, name) => {
                            let w = header.len();
                            header[c % w] = name;
                        }
                        _ => {}
                    }
                }
                let spec = ColumnSpec {
                    sensors: (0..ns).map(|i| format!("s{i}")).collect(),
                    actions: (0..na).map(|i| format!("a{i}")).collect(),
                    episode: Some("episode".into()),
                    ..ColumnSpec::default()
                };
                CsvCase {
                    header,
                    rows,
                    crlf,
                    bom,
                    spec,
                }
            })
    })
}

/// A scratch file unique to this process and target.
fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("coherence-fuzz-{}-{name}", std::process::id()))
}

/// Small maps, so that analysing an accepted table costs little.
fn small_config() -> AnalyzeConfig {
    AnalyzeConfig {
        sensor_map: SomParams::with_grid(3, 3).with_seed(1),
        action_map: SomParams::with_grid(3, 3).with_seed(2),
        stability_seeds: 0,
        ..AnalyzeConfig::default()
    }
}

fn check_table(table: &Table, origin: &str) -> Result<(), TestCaseError> {
    prop_assert_eq!(
        table.sensors.len(),
        table.len() * table.sensor_dim(),
        "{}",
        origin
    );
    prop_assert_eq!(
        table.actions.len(),
        table.len() * table.action_dim(),
        "{}",
        origin
    );
    prop_assert!(
        table
            .sensors
            .iter()
            .chain(&table.actions)
            .all(|v| v.is_finite()),
        "non-finite value accepted from {}",
        origin
    );
    // An accepted table analyses to a result or an error, never a panic.
    let _ = analyze(table, &small_config(), &mut |_| {});
    Ok(())
}

fn read_csv(path: &Path, case: &CsvCase) -> Result<(), TestCaseError> {
    std::fs::write(path, case.text()).map_err(|e| TestCaseError::fail(e.to_string()))?;
    if let Ok(table) = coherence_analyze::input::read(path, &case.spec) {
        check_table(&table, &case.text())?;
    }
    Ok(())
}

#[test]
fn csv_input_never_panics_and_accepts_only_finite_tables() {
    let path = scratch("case.csv");
    coherence_fuzz::explore("csv", csv_case(), |case| read_csv(&path, &case));
    let _ = std::fs::remove_file(path);
}

#[derive(Debug, Clone)]
struct ParquetCase {
    rows: usize,
    /// Per sensor-list row: its length (8 is right) and whether it is null.
    lists: Vec<(usize, bool)>,
    /// Action values; NaN sometimes.
    actions: Vec<f64>,
    /// Episode as integers (true) or text.
    int_episode: bool,
    /// Bytes to overwrite (position, value) and where to cut the file.
    flips: Vec<(usize, u8)>,
    cut: Option<usize>,
}

fn parquet_case() -> impl Strategy<Value = ParquetCase> {
    (1usize..40).prop_flat_map(|rows| {
        let list = prop_oneof![8 => Just((8usize, false)), 1 => (0usize..12, any::<bool>())];
        let action = prop_oneof![
            10 => -20.0f64..20.0,
            1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, 1e300]),
        ];
        (
            Just(rows),
            prop::collection::vec(list, rows),
            prop::collection::vec(action, rows),
            any::<bool>(),
            prop::option::weighted(
                0.3,
                prop::collection::vec((any::<usize>(), any::<u8>()), 1..4),
            ),
            prop::option::weighted(0.15, any::<usize>()),
        )
            .prop_map(
                |(rows, lists, actions, int_episode, flips, cut)| ParquetCase {
                    rows,
                    lists,
                    actions,
                    int_episode,
                    flips: flips.unwrap_or_default(),
                    cut,
                },
            )
    })
}

fn parquet_bytes(case: &ParquetCase) -> Result<Vec<u8>, TestCaseError> {
    let fail = |e: &dyn std::fmt::Display| TestCaseError::fail(e.to_string());
    let mut state = ListBuilder::new(Float32Builder::new());
    for (k, &(len, null)) in case.lists.iter().enumerate() {
        if null {
            state.append(false);
        } else {
            for i in 0..len {
                state.values().append_value((k * 8 + i) as f32 / 100.0);
            }
            state.append(true);
        }
    }
    let episode: ArrayRef = if case.int_episode {
        Arc::new(Int64Array::from_iter_values(
            (0..case.rows).map(|k| (k / 5) as i64),
        ))
    } else {
        Arc::new(StringArray::from_iter_values(
            (0..case.rows).map(|k| format!("ep{}", k / 5)),
        ))
    };
    let batch = RecordBatch::try_from_iter([
        ("observation.state", Arc::new(state.finish()) as ArrayRef),
        (
            "action",
            Arc::new(Float64Array::from(case.actions.clone())) as ArrayRef,
        ),
        ("episode_index", episode),
    ])
    .map_err(|e| fail(&e))?;
    let mut bytes = Vec::new();
    let mut w = ArrowWriter::try_new(&mut bytes, batch.schema(), None).map_err(|e| fail(&e))?;
    w.write(&batch).map_err(|e| fail(&e))?;
    w.close().map_err(|e| fail(&e))?;
    let n = bytes.len();
    for &(pos, v) in &case.flips {
        bytes[pos % n] = v;
    }
    if let Some(c) = case.cut {
        bytes.truncate(c % n);
    }
    Ok(bytes)
}

/// The columns of the generated Parquet files, as a LeRobot data set names them.
fn parquet_spec() -> ColumnSpec {
    ColumnSpec {
        sensors: vec!["observation.state".into()],
        actions: vec!["action".into()],
        episode: Some("episode_index".into()),
        ..ColumnSpec::default()
    }
}

#[test]
fn parquet_input_never_panics_and_accepts_only_finite_tables() {
    let path = scratch("case.parquet");
    let spec = parquet_spec();
    coherence_fuzz::explore("parquet", parquet_case(), |case| {
        let bytes = parquet_bytes(&case)?;
        std::fs::write(&path, &bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
        if let Ok(table) = coherence_analyze::input::read(&path, &spec) {
            check_table(&table, &format!("{case:?}"))?;
        }
        Ok(())
    });
    let _ = std::fs::remove_file(path);
}

#[test]
fn the_generators_make_readable_tables_too() {
    let path = scratch("sample.csv");
    let csv_ok = coherence_fuzz::sample(&csv_case(), 300)
        .iter()
        .filter(|case| {
            std::fs::write(&path, case.text()).is_ok()
                && coherence_analyze::input::read(&path, &case.spec).is_ok_and(|t| !t.is_empty())
        })
        .count();
    let path = scratch("sample.parquet");
    let spec = parquet_spec();
    let parquet_ok = coherence_fuzz::sample(&parquet_case(), 300)
        .iter()
        .filter(|case| {
            parquet_bytes(case).is_ok_and(|b| std::fs::write(&path, b).is_ok())
                && coherence_analyze::input::read(&path, &spec).is_ok_and(|t| !t.is_empty())
        })
        .count();
    assert!(
        csv_ok >= 15 && parquet_ok >= 15,
        "readable: {csv_ok} CSV, {parquet_ok} Parquet of 300"
    );
}

/// Found by this target (a 45 s run): one byte set to 48 made the parquet crate's dictionary
/// decoder hit an `expect` and panic. The reader now reports damaged Parquet data instead.
#[test]
fn regression_one_flipped_byte_made_the_parquet_decoder_panic() {
    let case = ParquetCase {
        rows: 3,
        lists: vec![(8, false); 3],
        actions: vec![0.0, -2.972190926973857, -12.948768560672942],
        int_episode: false,
        flips: vec![(11805057442923425852, 48)],
        cut: None,
    };
    let path = scratch("regression.parquet");
    let bytes = parquet_bytes(&case).expect("the file is written");
    std::fs::write(&path, bytes).expect("scratch file");
    let spec = parquet_spec();
    let read =
        std::panic::catch_unwind(|| coherence_analyze::input::read(&path, &spec).map(|_| ()));
    let _ = std::fs::remove_file(&path);
    assert!(read.is_ok(), "the reader panicked");
}
