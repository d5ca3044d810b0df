//! The host's own checks before a call: that a name exists, that a variable or value reference
//! has the type asked for, that there are as many values as the references stand for (one per
//! scalar, one per element of an FMI 3.0 array). The same for both standards.

use crate::Error;
use std::collections::{BTreeMap, HashMap};

/// Every variable's value reference, type and number of values, by name and by type.
pub(crate) struct Variables {
    model: String,
    type_names: &'static [&'static str],
    by_name: HashMap<String, (u32, usize)>,
    /// For each type, its value references with their variable's name and number of values
    /// (`None`: an array whose size the description does not give).
    by_type: Vec<BTreeMap<u32, (String, Option<usize>)>>,
    /// For each type, indexed by value reference, its variable's number of values plus one, 0 for
    /// a reference the map must answer (none of this type, an array of no given size, a size too
    /// large): a master's inner loop checks each reference with one load instead of a tree search
    /// (a tenth of the ride study's time). Empty where the references are too sparse.
    dense: Vec<Vec<u32>>,
}

/// References up to this many times the number of variables (plus a small margin) get a dense
/// table; beyond it the map alone answers.
const DENSE_SPREAD: usize = 4;

impl Variables {
    /// From (name, value reference, type index into `type_names`, number of values) of every
    /// variable.
    pub(crate) fn new<'a>(
        model: &str,
        type_names: &'static [&'static str],
        variables: impl Iterator<Item = (&'a str, u32, usize, Option<usize>)>,
    ) -> Variables {
        let mut by_type = vec![BTreeMap::new(); type_names.len()];
        let mut by_name = HashMap::new();
        for (name, vr, ty, size) in variables {
            by_type[ty].entry(vr).or_insert((name.to_string(), size));
            by_name.insert(name.to_string(), (vr, ty));
        }
        let dense = by_type
            .iter()
            .map(|refs| {
                let end = refs.last_key_value().map_or(0, |(&vr, _)| vr as usize + 1);
                if end > DENSE_SPREAD * refs.len() + 1024 {
                    return Vec::new();
                }
                let mut table = vec![0; end];
                for (&vr, (_, size)) in refs {
                    let plus_one = size.and_then(|n| u32::try_from(n).ok()?.checked_add(1));
                    table[vr as usize] = plus_one.unwrap_or(0);
                }
                table
            })
            .collect();
        Variables {
            model: model.to_string(),
            type_names,
            by_name,
            by_type,
            dense,
        }
    }

    /// The model's name.
    pub(crate) fn model(&self) -> &str {
        &self.model
    }

    /// Whether a variable is called `name`.
    pub(crate) fn has(&self, name: &str) -> bool {
        self.by_name.contains_key(name)
    }

    fn lookup(&self, name: &str) -> Result<(u32, usize), Error> {
        self.by_name
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownVariable {
                name: name.to_string(),
                model: self.model.clone(),
            })
    }

    /// The value reference of `name`.
    pub(crate) fn reference(&self, name: &str) -> Result<u32, Error> {
        Ok(self.lookup(name)?.0)
    }

    /// The value reference of `name`, which must have type `ty`.
    pub(crate) fn typed(&self, name: &str, ty: usize) -> Result<u32, Error> {
        let (vr, actual) = self.lookup(name)?;
        if actual != ty {
            return Err(Error::WrongType {
                name: name.to_string(),
                expected: self.type_names[ty],
                actual: self.type_names[actual],
            });
        }
        Ok(vr)
    }

    /// The value references of `names`, each of type `ty`.
    pub(crate) fn all_typed(&self, names: &[&str], ty: usize) -> Result<Vec<u32>, Error> {
        names.iter().map(|n| self.typed(n, ty)).collect()
    }

    /// The value reference of `name`, of type `ty` and one value (a scalar, or an array of
    /// one element).
    pub(crate) fn scalar(&self, name: &str, ty: usize) -> Result<u32, Error> {
        let (vr, elements) = self.array(name, ty)?;
        if elements != 1 {
            return Err(Error::ArrayVariable {
                name: name.to_string(),
                elements: Some(elements),
            });
        }
        Ok(vr)
    }

    /// The value reference of `name`, of type `ty`, and its number of values.
    pub(crate) fn array(&self, name: &str, ty: usize) -> Result<(u32, usize), Error> {
        let vr = self.typed(name, ty)?;
        Ok((vr, self.check(&[vr], ty)?))
    }

    /// That every reference is one of a variable of type `ty`; their number of values.
    pub(crate) fn check(&self, refs: &[u32], ty: usize) -> Result<usize, Error> {
        let dense = &self.dense[ty];
        let mut total = 0;
        for &vr in refs {
            match dense.get(vr as usize) {
                Some(&n) if n > 0 => total += n as usize - 1,
                _ => return self.check_by_map(refs, ty),
            }
        }
        Ok(total)
    }

    /// [`Self::check`] by the map alone: the authority, and the one that names what is wrong.
    fn check_by_map(&self, refs: &[u32], ty: usize) -> Result<usize, Error> {
        let mut total = 0;
        for &value_reference in refs {
            match self.by_type[ty].get(&value_reference) {
                None => {
                    return Err(Error::UnknownReference {
                        value_reference,
                        expected: self.type_names[ty],
                        model: self.model.clone(),
                    })
                }
                Some((name, None)) => {
                    return Err(Error::ArrayVariable {
                        name: name.clone(),
                        elements: None,
                    })
                }
                Some((_, Some(n))) => total += n,
            }
        }
        Ok(total)
    }

    /// That `refs` are of type `ty` and stand for `values` values, as `call` needs.
    pub(crate) fn values(
        &self,
        call: &'static str,
        refs: &[u32],
        ty: usize,
        values: usize,
    ) -> Result<usize, Error> {
        let expected = self.check(refs, ty)?;
        if expected != values {
            return Err(Error::LengthMismatch {
                call,
                references: refs.len(),
                expected,
                values,
            });
        }
        Ok(expected)
    }
}

/// That there is one value per reference.
pub(crate) fn lengths(call: &'static str, references: usize, values: usize) -> Result<(), Error> {
    if references == values {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            call,
            references,
            expected: references,
            values,
        })
    }
}

/// (name, value) pairs split into the references of `ty` and the values.
pub(crate) fn split<T: Copy>(
    variables: &Variables,
    pairs: &[(&str, T)],
    ty: usize,
) -> Result<(Vec<u32>, Vec<T>), Error> {
    let refs = pairs
        .iter()
        .map(|(n, _)| variables.typed(n, ty))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((refs, pairs.iter().map(|(_, v)| *v).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TYPES: [&str; 2] = ["Float64", "Int32"];

    fn table() -> Variables {
        let rows = [
            ("x", 1, 0, Some(1)),
            ("T", 2, 0, Some(8)),
            ("n", 3, 1, Some(3)),
            ("sized", 4, 0, None),
        ];
        Variables::new("M", &TYPES, rows.into_iter())
    }

    #[test]
    fn an_array_reference_stands_for_all_its_elements() {
        let v = table();
        assert_eq!(v.check(&[1, 2], 0), Ok(9));
        assert_eq!(v.values("fmi3GetFloat64", &[2, 1], 0, 9), Ok(9));
        assert_eq!(v.array("T", 0), Ok((2, 8)));
        assert_eq!(v.scalar("x", 0), Ok(1));
        let e = v.values("fmi3SetFloat64", &[2], 0, 1).unwrap_err();
        assert_eq!(
            e.to_string(),
            "fmi3SetFloat64: 1 value reference stands for 8 values (an array's reference for \
             each of its elements), but 1 values were given"
        );
        let e = v.scalar("n", 1).unwrap_err().to_string();
        assert!(
            e.starts_with("n is an array of 3 elements, not a scalar"),
            "{e}"
        );
        let e = v.check(&[4], 0).unwrap_err().to_string();
        assert!(
            e.contains("sized is an array whose size a structural parameter holds"),
            "{e}"
        );
        assert!(matches!(
            v.check(&[3], 0),
            Err(Error::UnknownReference {
                value_reference: 3,
                ..
            })
        ));
    }

    #[test]
    fn the_dense_table_answers_as_the_map_does() {
        let sparse = [("far", 4_000_000_000, 0, Some(2)), ("near", 0, 1, Some(1))];
        for v in [table(), Variables::new("S", &TYPES, sparse.into_iter())] {
            assert!(v.dense[0].len() <= 5, "{:?}", v.dense[0]);
            for ty in 0..TYPES.len() {
                for vr in (0..8).chain([3_999_999_999, 4_000_000_000, u32::MAX]) {
                    assert_eq!(v.check(&[vr], ty), v.check_by_map(&[vr], ty), "{vr} {ty}");
                    assert_eq!(
                        v.check(&[1, vr], ty),
                        v.check_by_map(&[1, vr], ty),
                        "1, {vr} {ty}"
                    );
                }
            }
        }
    }
}
