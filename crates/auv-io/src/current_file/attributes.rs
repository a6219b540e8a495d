//! NetCDF attributes as the readers need them: text attributes, and the packing
//! (`scale_factor`, `add_offset`) checked finite.

use super::*;

/// A variable's `scale_factor` and `add_offset`, when it has them, are finite numbers.
pub(crate) fn packing_is_finite(
    file: &str,
    v: &netcdf_reader::NcVariable,
) -> Result<(), InputError> {
    for key in ["scale_factor", "add_offset"] {
        let bad = v.attributes.iter().find(|a| a.name == key).and_then(|a| {
            let values: Vec<f64> = match &a.value {
                netcdf_reader::NcAttrValue::Floats(x) => x.iter().map(|f| f64::from(*f)).collect(),
                netcdf_reader::NcAttrValue::Doubles(x) => x.clone(),
                _ => Vec::new(),
            };
            values.into_iter().find(|x| !x.is_finite())
        });
        if let Some(x) = bad {
            return Err(err(
                file,
                format!(
                    "variable `{}`: its {key} is {x}, not a number its packed values can be unpacked by (the file's metadata is damaged)",
                    v.name
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn attr_str(v: &netcdf_reader::NcVariable, name: &str) -> Option<String> {
    v.attributes
        .iter()
        .find(|a| a.name == name)
        .and_then(|a| match &a.value {
            netcdf_reader::NcAttrValue::Chars(s) => Some(s.trim_end_matches('\0').to_string()),
            netcdf_reader::NcAttrValue::Strings(s) => s.first().cloned(),
            _ => None,
        })
}
