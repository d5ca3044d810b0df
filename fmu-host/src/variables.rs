//! The host's own checks before a call: that a name exists, that a variable or value reference
//! has the type asked for, that there is one value per reference. The same for both standards.

use crate::Error;
use std::collections::HashMap;

/// Every variable's value reference and type, by name and by type.
pub(crate) struct Variables {
    model: String,
    type_names: &'static [&'static str],
    by_name: HashMap<String, (u32, usize)>,
    /// The value references of each type, sorted.
    by_type: Vec<Vec<u32>>,
}

impl Variables {
    /// From (name, value reference, type index into `type_names`) of every variable.
    pub(crate) fn new<'a>(
        model: &str,
        type_names: &'static [&'static str],
        variables: impl Iterator<Item = (&'a str, u32, usize)>,
    ) -> Variables {
        let mut by_type = vec![vec![]; type_names.len()];
        let mut by_name = HashMap::new();
        for (name, vr, ty) in variables {
            by_type[ty].push(vr);
            by_name.insert(name.to_string(), (vr, ty));
        }
        for list in &mut by_type {
            list.sort_unstable();
            list.dedup();
        }
        Variables {
            model: model.to_string(),
            type_names,
            by_name,
            by_type,
        }
    }

    /// The model's name.
    pub(crate) fn model(&self) -> &str {
        &self.model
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

    /// That every reference is one of a variable of type `ty`.
    pub(crate) fn check(&self, refs: &[u32], ty: usize) -> Result<(), Error> {
        match refs
            .iter()
            .find(|r| self.by_type[ty].binary_search(r).is_err())
        {
            Some(&value_reference) => Err(Error::UnknownReference {
                value_reference,
                expected: self.type_names[ty],
                model: self.model.clone(),
            }),
            None => Ok(()),
        }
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
