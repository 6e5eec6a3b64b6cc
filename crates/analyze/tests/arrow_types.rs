//! Every Arrow type a writer may choose for the same data, written with arrow-rs and read
//! back: strings as `Utf8`, `LargeUtf8` (pandas 3), `Utf8View` and dictionaries; lists as
//! `List`, `LargeList` and `FixedSizeList`; every float and integer width. Each case first
//! checks that the file really holds the type under test (Parquet keeps the Arrow schema),
//! so a writer that quietly normalised it would fail here rather than test nothing.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::types::*;
use arrow_array::{
    ArrayRef, BooleanArray, DictionaryArray, FixedSizeListArray, Float16Array, Float32Array,
    Float64Array, Int16Array, Int32Array, Int64Array, Int8Array, LargeListArray, LargeStringArray,
    ListArray, RecordBatch, StringArray, StringViewArray, UInt16Array, UInt32Array, UInt64Array,
    UInt8Array,
};
use arrow_schema::{DataType, Field, Schema};
use coherence_analyze::{input, ColumnSpec};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;

use crate::lerobot::{by_task, copy_dir, fixture, scratch};

/// Writes `columns` as one Parquet file at `path`, every column nullable.
fn write(path: &Path, columns: &[(&str, ArrayRef)]) {
    let fields: Vec<Field> = columns
        .iter()
        .map(|(name, a)| Field::new(*name, a.data_type().clone(), true))
        .collect();
    let schema = Arc::new(Schema::new(fields));
    let arrays = columns.iter().map(|(_, a)| a.clone()).collect();
    let batch = RecordBatch::try_new(schema.clone(), arrays).unwrap();
    let mut w = ArrowWriter::try_new(File::create(path).unwrap(), schema, None).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
}

/// The Arrow type of column `name` as a reader of `path` sees it.
fn type_in_file(path: &Path, name: &str) -> DataType {
    let b = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    b.schema()
        .field_with_name(name)
        .unwrap()
        .data_type()
        .clone()
}

/// `values` in each physical string type.
fn string_arrays(values: &[&str]) -> Vec<ArrayRef> {
    let mut uniques: Vec<&str> = Vec::new();
    for v in values {
        if !uniques.contains(v) {
            uniques.push(v);
        }
    }
    let keys: Vec<i16> = values
        .iter()
        .map(|v| uniques.iter().position(|u| u == v).unwrap() as i16)
        .collect();
    vec![
        Arc::new(StringArray::from(values.to_vec())),
        Arc::new(LargeStringArray::from(values.to_vec())),
        Arc::new(StringViewArray::from(values.to_vec())),
        Arc::new(
            values
                .iter()
                .copied()
                .collect::<DictionaryArray<Int32Type>>(),
        ),
        Arc::new(
            DictionaryArray::<Int16Type>::try_new(
                Int16Array::from(keys),
                Arc::new(LargeStringArray::from(uniques)),
            )
            .unwrap(),
        ),
    ]
}

fn spec(sensors: &[&str]) -> ColumnSpec {
    ColumnSpec {
        sensors: sensors.iter().map(|s| s.to_string()).collect(),
        actions: vec!["a".into()],
        episode: Some("ep".into()),
        operator: Some("op".into()),
        ..ColumnSpec::default()
    }
}

fn dir(name: &str) -> PathBuf {
    scratch(&format!("arrow-{name}"))
}

#[test]
fn episode_and_operator_columns_read_in_every_string_type() {
    let d = dir("strings");
    let episodes = ["e1", "e1", "e2", "e2", "e3", "e3"];
    let operators = ["ann", "ann", "ann", "bob", "bob", "bob"];
    let cases = string_arrays(&episodes)
        .into_iter()
        .zip(string_arrays(&operators));
    for (k, (ep, op)) in cases.enumerate() {
        let want = ep.data_type().clone();
        let path = d.join(format!("strings-{k}.parquet"));
        let x: ArrayRef = Arc::new(Float64Array::from_iter_values((0..6).map(f64::from)));
        write(&path, &[("x", x.clone()), ("a", x), ("ep", ep), ("op", op)]);
        assert_eq!(type_in_file(&path, "ep"), want);
        let t = input::read(&path, &spec(&["x"])).unwrap();
        assert_eq!(t.episode_names, ["e1", "e2", "e3"], "{want}");
        assert_eq!(t.episode, [0, 0, 1, 1, 2, 2], "{want}");
        assert_eq!(t.operator_names, ["ann", "bob"], "{want}");
        assert_eq!(t.operator, Some(vec![0, 0, 0, 1, 1, 1]), "{want}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Row `r`, element `k` of the list columns below: small integers, exact in every type.
fn element(r: usize, k: usize) -> u8 {
    (r * 3 + k) as u8
}

fn rows<T>(f: impl Fn(u8) -> T) -> Vec<Option<Vec<Option<T>>>> {
    (0..6)
        .map(|r| Some((0..3).map(|k| Some(f(element(r, k)))).collect()))
        .collect()
}

#[test]
fn list_columns_expand_in_every_list_type_and_element_type() {
    let d = dir("lists");
    let lists: Vec<ArrayRef> = vec![
        Arc::new(ListArray::from_iter_primitive::<Float32Type, _, _>(rows(
            f32::from,
        ))),
        Arc::new(LargeListArray::from_iter_primitive::<Float64Type, _, _>(
            rows(f64::from),
        )),
        Arc::new(FixedSizeListArray::from_iter_primitive::<Float32Type, _, _>(rows(f32::from), 3)),
        Arc::new(LargeListArray::from_iter_primitive::<Int32Type, _, _>(
            rows(i32::from),
        )),
        Arc::new(FixedSizeListArray::from_iter_primitive::<UInt16Type, _, _>(
            rows(u16::from),
            3,
        )),
        Arc::new(ListArray::from_iter_primitive::<Int8Type, _, _>(rows(
            |v| v as i8,
        ))),
    ];
    let want: Vec<f64> = (0..6)
        .flat_map(|r| (0..3).map(move |k| f64::from(element(r, k))))
        .collect();
    for (k, state) in lists.into_iter().enumerate() {
        let ty = state.data_type().clone();
        let path = d.join(format!("list-{k}.parquet"));
        let a: ArrayRef = Arc::new(Float64Array::from(vec![0.5; 6]));
        let ep: ArrayRef = Arc::new(Int64Array::from(vec![0; 6]));
        write(
            &path,
            &[("state", state), ("a", a), ("ep", ep.clone()), ("op", ep)],
        );
        assert_eq!(type_in_file(&path, "state"), ty);
        let t = input::read(&path, &spec(&["state"])).unwrap();
        assert_eq!(t.sensors, want, "{ty}");
        assert_eq!(t.sensor_names, ["state[0]", "state[1]", "state[2]"], "{ty}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn scalar_columns_read_in_every_float_and_integer_type() {
    let d = dir("scalars");
    let v = |r: usize| (r * 7 % 11) as u8;
    let r6 = || (0..6usize).map(v);
    let dict = DictionaryArray::<Int32Type>::try_new(
        Int32Array::from_iter_values(r6().map(|x| i32::from(x % 2))),
        Arc::new(Float64Array::from(vec![0.25, 8.5])),
    )
    .unwrap();
    let columns: Vec<(&str, ArrayRef)> = vec![
        (
            "f64",
            Arc::new(Float64Array::from_iter_values(r6().map(f64::from))),
        ),
        (
            "f32",
            Arc::new(Float32Array::from_iter_values(r6().map(f32::from))),
        ),
        (
            "f16",
            Arc::new(Float16Array::from_iter_values(
                r6().map(|x| half::f16::from_f32(f32::from(x))),
            )),
        ),
        (
            "i8",
            Arc::new(Int8Array::from_iter_values(r6().map(|x| x as i8))),
        ),
        (
            "i16",
            Arc::new(Int16Array::from_iter_values(r6().map(i16::from))),
        ),
        (
            "i32",
            Arc::new(Int32Array::from_iter_values(r6().map(i32::from))),
        ),
        (
            "i64",
            Arc::new(Int64Array::from_iter_values(r6().map(i64::from))),
        ),
        ("u8", Arc::new(UInt8Array::from_iter_values(r6()))),
        (
            "u16",
            Arc::new(UInt16Array::from_iter_values(r6().map(u16::from))),
        ),
        (
            "u32",
            Arc::new(UInt32Array::from_iter_values(r6().map(u32::from))),
        ),
        (
            "u64",
            Arc::new(UInt64Array::from_iter_values(r6().map(u64::from))),
        ),
        (
            "bool",
            Arc::new(BooleanArray::from_iter(r6().map(|x| Some(x % 2 == 1)))),
        ),
        ("dict", Arc::new(dict)),
    ];
    let names: Vec<&str> = columns.iter().map(|(n, _)| *n).collect();
    let types: Vec<DataType> = columns.iter().map(|(_, a)| a.data_type().clone()).collect();
    let path = d.join("scalars.parquet");
    let ep: ArrayRef = Arc::new(Int64Array::from(vec![0; 6]));
    let mut all = columns;
    all.push(("a", Arc::new(Float64Array::from(vec![0.5; 6]))));
    all.push(("ep", ep.clone()));
    all.push(("op", ep));
    write(&path, &all);
    for (name, ty) in names.iter().zip(&types) {
        assert_eq!(&type_in_file(&path, name), ty, "{name}");
    }
    let t = input::read(&path, &spec(&names)).unwrap();
    assert_eq!(t.sensor_names, names);
    for r in 0..6 {
        let x = f64::from(v(r));
        let mut want = vec![x; 11];
        want.push(f64::from(v(r) % 2));
        want.push([0.25, 8.5][usize::from(v(r) % 2)]);
        assert_eq!(&t.sensors[r * 13..(r + 1) * 13], want, "row {r}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The fixture's tasks, by task index.
const TASKS: [&str; 3] = [
    "wall following, operator ann",
    "wall following, operator bob",
    "wall following, operator cid",
];

/// The fixture with its `meta/tasks.parquet` replaced by `index` and `task` columns.
fn with_tasks(name: &str, index: ArrayRef, task: ArrayRef) -> PathBuf {
    let d = dir(name);
    copy_dir(&fixture(), &d);
    write(
        &d.join("meta/tasks.parquet"),
        &[("task_index", index), ("task", task)],
    );
    d
}

#[test]
fn operator_col_task_reads_tasks_in_every_string_and_integer_type() {
    // Listed out of index order: a task is found by its index, not its place.
    let order = [2usize, 0, 1];
    let names: Vec<&str> = order.iter().map(|&i| TASKS[i]).collect();
    let indices: Vec<ArrayRef> = vec![
        Arc::new(Int64Array::from_iter_values(order.map(|i| i as i64))),
        Arc::new(Int32Array::from_iter_values(order.map(|i| i as i32))),
        Arc::new(UInt8Array::from_iter_values(order.map(|i| i as u8))),
        Arc::new(UInt64Array::from_iter_values(order.map(|i| i as u64))),
        Arc::new(Int16Array::from_iter_values(order.map(|i| i as i16))),
    ];
    for (k, (index, task)) in indices.into_iter().zip(string_arrays(&names)).enumerate() {
        let label = format!(
            "task_index {}, task {}",
            index.data_type(),
            task.data_type()
        );
        let d = with_tasks(&format!("tasks-{k}"), index, task);
        let t = input::open(std::slice::from_ref(&d), &by_task()).unwrap();
        assert_eq!(t.operator_names, TASKS, "{label}");
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn tasks_of_the_wrong_type_are_refused_naming_the_file_and_column() {
    let floats = || -> ArrayRef { Arc::new(Float64Array::from(vec![0.0, 1.0, 2.0])) };
    let ints = || -> ArrayRef { Arc::new(Int64Array::from(vec![0, 1, 2])) };
    let d = with_tasks("bad-task", ints(), floats());
    let e = input::open(std::slice::from_ref(&d), &by_task())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("meta/tasks.parquet")
            && e.contains("column 'task': expected a string, found Float64"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
    let d = with_tasks(
        "bad-index",
        floats(),
        Arc::new(StringArray::from(TASKS.to_vec())),
    );
    let e = input::open(std::slice::from_ref(&d), &by_task())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("meta/tasks.parquet")
            && e.contains("data row 1, column 'task_index': expected an integer, found Float64"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_fixture_lerobot_wrote_under_pandas_3_holds_large_strings() {
    // What made `--operator-col task` fail before: pandas 3 writes the task as large_string.
    let tasks = fixture().join("meta/tasks.parquet");
    assert_eq!(type_in_file(&tasks, "task"), DataType::LargeUtf8);
    let t = input::open(&[fixture()], &by_task()).unwrap();
    assert_eq!(t.operator_names, TASKS);
}
