//! A reader of the recording's messages that trusts only what the file
//! says: each message is decoded by walking its channel's `ros2msg` schema
//! (the `.msg` text in the MCAP) over little-endian plain CDR, as Foxglove
//! does. It knows the field types `recording.mcap` uses: `bool`, `uint32`,
//! `uint64`, `float64`, `float64[]` and `string`.

use serde_json::{Map, Value};

/// The message `data` (encapsulation header first) as `{field: value}`,
/// following `schema`; an error names what did not fit.
pub fn decode(schema: &str, data: &[u8]) -> Result<Value, String> {
    let body = data
        .strip_prefix(&[0x00, 0x01, 0x00, 0x00])
        .ok_or("not little-endian plain CDR (header 00 01 00 00)")?;
    let mut reader = Reader { body, at: 0 };
    let mut fields = Map::new();
    for line in schema.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let (kind, name) = line
            .split_once(' ')
            .ok_or_else(|| format!("schema line {line:?}"))?;
        let value = match kind {
            "bool" => Value::Bool(reader.take(1, 1)?[0] != 0),
            "uint32" => u32::from_le_bytes(reader.array::<4>()?).into(),
            "uint64" => u64::from_le_bytes(reader.array::<8>()?).into(),
            "float64" => float(f64::from_le_bytes(reader.array::<8>()?)),
            "float64[]" => {
                let len = u32::from_le_bytes(reader.array::<4>()?);
                let items = (0..len).map(|_| Ok(float(f64::from_le_bytes(reader.array::<8>()?))));
                Value::Array(items.collect::<Result<_, String>>()?)
            }
            "string" => Value::String(reader.string()?),
            other => return Err(format!("field type {other} unknown to this reader")),
        };
        fields.insert(name.to_owned(), value);
    }
    if reader.at != body.len() {
        return Err(format!(
            "{} bytes past the last field",
            body.len() - reader.at
        ));
    }
    Ok(Value::Object(fields))
}

/// A number, or `null` for what JSON cannot hold.
fn float(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

struct Reader<'a> {
    body: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    /// `len` bytes after padding to `align` (CDR aligns each primitive to
    /// its size, counted from the first byte after the header).
    fn take(&mut self, len: usize, align: usize) -> Result<&[u8], String> {
        let start = self.at.next_multiple_of(align);
        let bytes = self
            .body
            .get(start..start + len)
            .ok_or_else(|| format!("message ends before byte {}", start + len))?;
        self.at = start + len;
        Ok(bytes)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        Ok(self.take(N, N)?.try_into().expect("N bytes"))
    }

    fn string(&mut self) -> Result<String, String> {
        let len = u32::from_le_bytes(self.array::<4>()?) as usize;
        let bytes = self.take(len, 1)?;
        let text = bytes.strip_suffix(&[0]).ok_or("string without its NUL")?;
        String::from_utf8(text.to_vec()).map_err(|e| e.to_string())
    }
}
