//! Bad input gets an error naming the row and column, never a panic.

use std::sync::Arc;

use arrow_array::builder::{Float64Builder, ListBuilder};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use coherence_analyze::{input, AnalyzeError, ColumnSpec};
use parquet::arrow::ArrowWriter;

fn spec() -> ColumnSpec {
    ColumnSpec {
        sensors: vec!["s1".into(), "s2".into()],
        actions: vec!["a".into()],
        episode: Some("ep".into()),
        ..ColumnSpec::default()
    }
}

fn csv_error(text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("coherence-analyze-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("t{}.csv", text.len()));
    std::fs::write(&path, text).unwrap();
    let e = input::read(&path, &spec())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_else(|| panic!("accepted:\n{text}"));
    std::fs::remove_file(&path).ok();
    e
}

#[test]
fn csv_errors_name_the_place() {
    let e = csv_error("s1,s2,ep\n1,2,x\n");
    assert!(
        e.contains("no column 'a'") && e.contains("s1, s2, ep"),
        "{e}"
    );
    let e = csv_error("s1,s2,a,ep\n1,2,3,x\n1,oops,3,x\n");
    assert!(
        e.contains("data row 2 (line 3), column 's2': 'oops' is not a number"),
        "{e}"
    );
    let e = csv_error("s1,s2,a,ep\n1,2,NaN,x\n");
    assert!(
        e.contains("data row 1 (line 2), column 'a'") && e.contains("not a finite number"),
        "{e}"
    );
    let e = csv_error("s1,s2,a,ep\n");
    assert!(e.contains("no data rows"), "{e}");
    let e = csv_error("s1,s2,a,ep\n1,2,3,x\n1,2,3\n");
    // A ragged line names its place the same way as a bad cell.
    assert!(
        e.contains("data row 2 (line 3) has 3 fields, the header has 4"),
        "{e}"
    );
}

#[test]
fn list_columns_expand_and_must_keep_their_length() {
    let dir = std::env::temp_dir().join(format!("coherence-analyze-pq-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, lengths: &[usize]| {
        let mut lb = ListBuilder::new(Float64Builder::new());
        for &n in lengths {
            for k in 0..n {
                lb.values().append_value(k as f64 / 10.0);
            }
            lb.append(true);
        }
        let schema = Arc::new(Schema::new(vec![
            Field::new(
                "observation.state",
                DataType::List(Arc::new(Field::new("item", DataType::Float64, true))),
                true,
            ),
            Field::new("action", DataType::Float64, false),
        ]));
        let cols: Vec<ArrayRef> = vec![
            Arc::new(lb.finish()),
            Arc::new(Float64Array::from(vec![0.5; lengths.len()])),
        ];
        let batch = RecordBatch::try_new(schema.clone(), cols).unwrap();
        let path = dir.join(name);
        let mut w =
            ArrowWriter::try_new(std::fs::File::create(&path).unwrap(), schema, None).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        path
    };
    let spec = ColumnSpec {
        sensors: vec!["observation.state".into()],
        actions: vec!["action".into()],
        ..ColumnSpec::default()
    };
    let ok = input::read(&write("ok.parquet", &[3, 3, 3]), &spec).unwrap();
    assert_eq!(
        ok.sensor_names,
        [
            "observation.state[0]",
            "observation.state[1]",
            "observation.state[2]"
        ]
    );
    assert_eq!(ok.len(), 3);
    match input::read(&write("ragged.parquet", &[3, 3, 2]), &spec) {
        Err(e @ AnalyzeError::ListLength { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains(
                    "data row 3, column 'observation.state': list of 2 values, earlier rows have 3"
                ),
                "{m}"
            );
        }
        other => panic!("expected a list-length error, got {other:?}"),
    }
    std::fs::write(dir.join("junk.parquet"), b"not parquet").unwrap();
    let e = input::read(&dir.join("junk.parquet"), &spec)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("junk.parquet: not a readable Parquet file"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
