//! What `sheen info --json` says about a shader, for every front end that
//! says it (the command line, the Python module's `shader_info`).

use sheen_rsl::ShaderProgram;

/// `sheen info --json`: a compiled shader's type, name and parameters
/// (type, array length, storage, output, default text and value) as JSON.
pub fn shader_json(p: &ShaderProgram) -> String {
    let params: Vec<String> = p
        .params
        .iter()
        .map(|param| {
            let value = match &param.default_value {
                Some(sheen_rsl::ParamValue::Floats(v)) => {
                    format!("[{}]", v.iter().map(|x| json_number(*x)).collect::<Vec<_>>().join(", "))
                }
                Some(sheen_rsl::ParamValue::Strings(v)) => {
                    format!("[{}]", v.iter().map(|x| json_string(x)).collect::<Vec<_>>().join(", "))
                }
                None => "null".into(),
            };
            format!(
                "    {{\"name\": {}, \"type\": {}, \"array\": {}, \"storage\": {}, \"output\": {}, \"default\": {}, \"value\": {}}}",
                json_string(&param.name),
                json_string(param.ty.base.name()),
                param.ty.array.map(|n| n.to_string()).unwrap_or_else(|| "null".into()),
                json_string(if param.varying { "varying" } else { "uniform" }),
                param.output,
                if param.default_text.is_empty() { "null".into() } else { json_string(&param.default_text) },
                value
            )
        })
        .collect();
    format!(
        "{{\n  \"type\": {},\n  \"name\": {},\n  \"parameters\": [\n{}\n  ]\n}}\n",
        json_string(p.kind.name()),
        json_string(&p.name),
        params.join(",\n")
    )
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn json_number(x: f32) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}
