//! `#[derive(FmuModel)]`: an FMU from a plain struct. Each field marked `#[variable(...)]` becomes a
//! row of the variable table (its doc comment the description, its value in `Default::default()`
//! the start value); a field marked `state` also gets its `der(...)` row. The derive implements
//! `fmu_export::FmuModel` on top of the author's `fmu_export::derive::Continuous` (the
//! derivatives), stepping Co-Simulation with the built-in error-controlled solver and saving FMU
//! states through serde. fmu-export re-exports it; its documentation has the attribute reference.
//!
//! A wrong attribute is a compile error at the attribute or the field, naming what is allowed.
//!
//! ```
//! use fmu_export::derive::Continuous;
//! use fmu_export::{FmuEnum, FmuModel};
//! use serde::{Deserialize, Serialize};
//!
//! /// How the heater is run
//! #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, FmuEnum)]
//! pub enum Mode {
//!     /// Never on
//!     Off,
//!     /// On all the time
//!     Boost,
//! }
//!
//! /// A heated room: c der(T) = p_heat [mode = Boost] - g (T - t_out)
//! #[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
//! pub struct Room {
//!     /// Room temperature
//!     #[variable(causality = output, state, unit = "K", display_unit = "degC", start = 288.15, name = "T")]
//!     temperature: f64,
//!     /// How the heater is run
//!     #[variable(causality = parameter, start = Mode::Boost)]
//!     mode: Mode,
//!     /// Heater power
//!     #[variable(causality = parameter, unit = "kW", min = 0.0, start = 2.0)]
//!     p_heat: f64,
//!     /// Heat capacity of the room
//!     #[variable(causality = parameter, unit = "kJ/K", min = 0.0, min_exclusive, start = 500.0)]
//!     c: f64,
//!     /// Thermal conductance of the walls
//!     #[variable(causality = parameter, unit = "W/K", min = 0.0, start = 50.0)]
//!     g: f64,
//!     /// Outside temperature
//!     #[variable(causality = parameter, unit = "K", display_unit = "degC", start = 273.15)]
//!     t_out: f64,
//! }
//!
//! impl Continuous for Room {
//!     fn derivatives(&self, der: &mut [f64]) {
//!         // The values are in the declared units: kW and kJ/K, W/K.
//!         let heat = if self.mode == Mode::Boost { self.p_heat } else { 0.0 };
//!         der[0] = (heat - 1e-3 * self.g * (self.temperature - self.t_out)) / self.c;
//!     }
//! }
//!
//! // The variable table: the fields in order, then der(T), made for the state (in K/s).
//! let names: Vec<_> = Room::info().variables.iter().map(|v| v.name).collect();
//! assert_eq!(names, ["T", "mode", "p_heat", "c", "g", "t_out", "der(T)"]);
//! let xml = fmu_export::describe::description_xml::<Room>().unwrap();
//! assert!(xml.contains(r#"<Item name="Boost""#) && xml.contains(r#"displayUnit="degC""#));
//! assert!(xml.contains(r#"<Unit name="K/s">"#));
//! ```

use model_description::units::{not_a_display_unit, parse_unit};
use proc_macro::TokenStream;
use proc_macro2::TokenStream as Tokens;
use quote::{format_ident, quote};
use syn::spanned::Spanned;
use syn::{Attribute, Data, DeriveInput, Error, Expr, Fields, Ident, LitStr, Result, Type};

/// Derives `fmu_export::FmuModel` for a struct; see fmu-export's `derive` module for the attributes.
#[proc_macro_derive(FmuModel, attributes(fmu, variable))]
pub fn derive_fmu_model(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as DeriveInput);
    match expand(&input) {
        Ok(tokens) => tokens.into(),
        Err(e) => {
            let mut tokens = e.into_compile_error();
            tokens.extend(stand_in(&input));
            tokens.into()
        }
    }
}

/// Derives `fmu_export::FmuEnum` for a fieldless enum: an FMI enumeration whose items are the
/// variants (their doc comments the descriptions), valued by their explicit discriminants, or
/// 1, 2, 3, ... in order where none is given.
#[proc_macro_derive(FmuEnum)]
pub fn derive_fmu_enum(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as DeriveInput);
    expand_enum(&input)
        .unwrap_or_else(Error::into_compile_error)
        .into()
}

fn expand_enum(input: &DeriveInput) -> Result<Tokens> {
    let ty = &input.ident;
    if !input.generics.params.is_empty() {
        return Err(Error::new(
            input.generics.span(),
            "FmuEnum cannot be derived for a generic enum: an FMI enumeration is one list of items",
        ));
    }
    let Data::Enum(data) = &input.data else {
        return Err(Error::new(
            ty.span(),
            "FmuEnum is derived for a fieldless enum: an FMI enumeration is a list of named items",
        ));
    };
    if data.variants.is_empty() {
        return Err(Error::new(
            ty.span(),
            "an FMI enumeration needs at least one item: give the enum a variant",
        ));
    }
    let mut errors = Errors::default();
    for v in &data.variants {
        if !matches!(v.fields, Fields::Unit) {
            errors.push(Error::new(
                v.fields.span(),
                format!(
                    "item `{}` carries data: the items of an FMI enumeration are names, each \
                     with a value (`{} = 1`)",
                    v.ident, v.ident
                ),
            ));
        }
    }
    let given = data
        .variants
        .iter()
        .filter(|v| v.discriminant.is_some())
        .count();
    if given != 0 && given != data.variants.len() {
        let first = data.variants.iter().find(|v| v.discriminant.is_none());
        errors.push(Error::new(
            first.map_or(ty.span(), |v| v.ident.span()),
            format!(
                "give every item a value (`{} = ...`) or none (then they are 1, 2, 3, ... in \
                 order): {given} of {} have one",
                first.map_or_else(String::new, |v| v.ident.to_string()),
                data.variants.len()
            ),
        ));
    }
    errors.finish()?;
    let variants: Vec<&Ident> = data.variants.iter().map(|v| &v.ident).collect();
    let values: Vec<Tokens> = (1i32..)
        .zip(&variants)
        .map(|(n, v)| {
            if given == 0 {
                quote!(#n)
            } else {
                quote!(#ty::#v as i32)
            }
        })
        .collect();
    let names: Vec<String> = variants.iter().map(ToString::to_string).collect();
    let docs: Vec<String> = data.variants.iter().map(|v| doc_of(&v.attrs)).collect();
    let name = ty.to_string();
    let description = doc_of(&input.attrs);
    let first = variants[0];
    // A discriminant beyond the i32 of FMI 2.0's Integer is refused where it is compiled.
    let fits = (given != 0).then(|| {
        let checks = variants.iter().map(|v| {
            let message = format!("the value of item `{v}` does not fit an i32 (FMI's Integer)");
            quote!(::core::assert!((#ty::#v as i128) == (#ty::#v as i32 as i128), #message);)
        });
        quote!(const _: () = { #(#checks)* };)
    });
    Ok(quote! {
        #fits
        impl ::fmu_export::FmuEnum for #ty {
            const TYPE: &'static ::fmu_export::EnumType = &::fmu_export::EnumType {
                name: #name,
                description: #description,
                items: &[#(::fmu_export::EnumItem {
                    name: #names,
                    value: #values,
                    description: #docs,
                }),*],
            };
            const FIRST: Self = #ty::#first;
            fn to_value(self) -> i32 {
                match self {
                    #(#ty::#variants => #values,)*
                }
            }
            fn from_value(value: i32) -> ::core::option::Option<Self> {
                #(if value == #values {
                    return ::core::option::Option::Some(#ty::#variants);
                })*
                ::core::option::Option::None
            }
        }
    })
}

/// Beside the errors of a struct the derive refused: an `FmuModel` impl that compiles and is
/// never run, so that `export_fmu!` and the author's own uses of the trait add no errors of their
/// own to the ones that name the mistakes. None for a generic struct, which is refused anyway.
fn stand_in(input: &DeriveInput) -> Tokens {
    if !input.generics.params.is_empty() {
        return Tokens::new();
    }
    let ty = &input.ident;
    let refused = format!("`{ty}`'s #[derive(FmuModel)] did not compile");
    quote! {
        impl ::fmu_export::FmuModel for #ty {
            fn info() -> &'static ::fmu_export::ModelInfo<Self> {
                ::core::unreachable!(#refused)
            }
            fn instantiate(
                _: ::core::option::Option<&::std::path::Path>,
            ) -> ::fmu_export::ModelResult<Self> {
                ::core::unreachable!(#refused)
            }
            fn update(&mut self) -> ::fmu_export::ModelResult {
                ::core::unreachable!(#refused)
            }
            fn do_step(&mut self, _: f64, _: f64, _: &[f64]) -> ::fmu_export::ModelResult {
                ::core::unreachable!(#refused)
            }
            fn save(&self, _: &mut ::fmu_export::bytes::Writer) {
                ::core::unreachable!(#refused)
            }
            fn restore(
                _: &mut ::fmu_export::bytes::Reader<'_>,
                _: ::core::option::Option<&::std::path::Path>,
            ) -> ::fmu_export::ModelResult<Self> {
                ::core::unreachable!(#refused)
            }
        }
    }
}

/// The errors found so far, each at its own span: every mistake is reported, not only the first.
#[derive(Default)]
struct Errors(Option<Error>);

impl Errors {
    fn push(&mut self, e: Error) {
        match &mut self.0 {
            Some(all) => all.combine(e),
            None => self.0 = Some(e),
        }
    }

    fn finish(self) -> Result<()> {
        self.0.map_or(Ok(()), Err)
    }
}

/// (attribute value, the name of its fmu_export enum variant).
type Choices = &'static [(&'static str, &'static str)];

const CAUSALITIES: Choices = &[
    ("parameter", "Parameter"),
    ("calculated_parameter", "CalculatedParameter"),
    ("input", "Input"),
    ("output", "Output"),
    ("local", "Local"),
    ("independent", "Independent"),
];
const VARIABILITIES: Choices = &[
    ("constant", "Constant"),
    ("fixed", "Fixed"),
    ("tunable", "Tunable"),
    ("discrete", "Discrete"),
    ("continuous", "Continuous"),
];
const INITIALS: Choices = &[
    ("exact", "Exact"),
    ("approx", "Approx"),
    ("calculated", "Calculated"),
];
const SOLVERS: Choices = &[("dopri5", "Dopri5"), ("radau5", "Radau5")];
const FIELD_KEYS: &str = "causality, variability, initial, start, unit, display_unit, min, \
                          min_exclusive, max, nominal, state, der_unit, depends_on, name";
const STRUCT_KEYS: &str = "model_identifier, name, version, author, start_time, stop_time, \
                           step_size, tolerance, solver, event_indicators, stepper, \
                           directional_derivatives";

/// The variabilities FMI 2.0 allows with each causality.
fn allowed_variabilities(causality: &str) -> &'static [&'static str] {
    match causality {
        "parameter" | "calculated_parameter" => &["fixed", "tunable"],
        "input" => &["discrete", "continuous"],
        "independent" => &["continuous"],
        "output" => &["constant", "discrete", "continuous"],
        _ => &["constant", "fixed", "tunable", "discrete", "continuous"],
    }
}

/// An attribute value chosen from `choices`, or an error naming them.
fn choose(value: &Ident, what: &str, choices: Choices) -> Result<(String, Ident)> {
    let text = value.to_string();
    match choices.iter().find(|(name, _)| *name == text) {
        Some((name, variant)) => Ok((name.to_string(), Ident::new(variant, value.span()))),
        None => Err(Error::new(
            value.span(),
            format!(
                "unknown {what} `{text}`; expected one of: {}",
                choices.iter().map(|c| c.0).collect::<Vec<_>>().join(", ")
            ),
        )),
    }
}

/// The FMI type of a field.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Real,
    Integer,
    Boolean,
    String,
    /// A type with `#[derive(FmuEnum)]` (checked by the compiler, at the field's type).
    Enumeration,
}

/// The Rust types no FMI type stands for (FMI 2.0 has one integer and one float).
const PRIMITIVES: &[&str] = &[
    "u8", "u16", "u32", "u64", "u128", "usize", "i8", "i16", "i64", "i128", "isize", "f32", "char",
    "str", "Option", "Vec", "Box",
];

/// A path without generic arguments, which may name an enum of the author's.
fn plain_path(ty: &Type) -> bool {
    match ty {
        Type::Path(p) => p
            .path
            .segments
            .iter()
            .all(|s| matches!(s.arguments, syn::PathArguments::None)),
        _ => false,
    }
}

/// The FMI type of a field and, for an array (`[f64; 8]`, `[[f64; 3]; 2]`), its dimensions.
fn kind_and_dims(ty: &Type) -> Result<(Kind, Vec<usize>)> {
    let Type::Array(array) = ty else {
        return Ok((kind_of(ty)?, vec![]));
    };
    let len =
        match &array.len {
            Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Int(n),
                ..
            }) => n.base10_parse::<usize>()?,
            other => return Err(Error::new(
                other.span(),
                "an array variable's length is an integer literal (`[f64; 8]`): the derive names \
                 each element when it expands",
            )),
        };
    if len == 0 {
        return Err(Error::new(
            array.len.span(),
            "an array variable has at least one element",
        ));
    }
    let (kind, mut dims) = kind_and_dims(&array.elem)?;
    if dims.len() > 1 || !matches!(kind, Kind::Real | Kind::Integer | Kind::Boolean) {
        return Err(Error::new(
            array.elem.span(),
            "an array variable is a vector or a matrix of f64, i32 or bool: `[f64; N]`, \
             `[[f64; M]; N]`",
        ));
    }
    dims.insert(0, len);
    Ok((kind, dims))
}

fn kind_of(ty: &Type) -> Result<Kind> {
    let name = match ty {
        Type::Path(p) if p.qself.is_none() => p.path.segments.last().map(|s| s.ident.to_string()),
        _ => None,
    };
    match name.as_deref() {
        Some("f64") => Ok(Kind::Real),
        Some("i32") => Ok(Kind::Integer),
        Some("bool") => Ok(Kind::Boolean),
        Some("String") => Ok(Kind::String),
        Some(other) if !PRIMITIVES.contains(&other) && plain_path(ty) => Ok(Kind::Enumeration),
        _ => Err(Error::new(
            ty.span(),
            "unsupported type for an FMU variable: use f64 (Real), i32 (Integer), bool (Boolean), \
             String, or an enum with #[derive(FmuEnum)] (Enumeration)",
        )),
    }
}

/// The doc comment, lines joined by spaces.
fn doc_of(attrs: &[Attribute]) -> String {
    let mut lines = vec![];
    for a in attrs.iter().filter(|a| a.path().is_ident("doc")) {
        if let syn::Meta::NameValue(nv) = &a.meta {
            if let Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(s),
                ..
            }) = &nv.value
            {
                lines.push(s.value().trim().to_string());
            }
        }
    }
    lines
        .into_iter()
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One `#[variable(...)]` field, or one element of an array field.
#[derive(Clone)]
struct FieldSpec {
    ident: Ident,
    kind: Kind,
    /// The field's Rust type (an array's element type, for an element).
    ty: Type,
    /// An array's dimensions (empty for a scalar).
    dims: Vec<usize>,
    /// How the value is reached from the model: `x`, or an array element `t[3]`, `a[0][1]`.
    access: Tokens,
    name: String,
    description: String,
    causality: (String, Ident),
    variability: (String, Ident),
    initial: Option<Ident>,
    unit: Option<LitStr>,
    /// `display_unit = "..."`: the unit a tool shows the value in.
    display_unit: Option<LitStr>,
    /// A state's derivative's unit: `der_unit`, else the state's unit per second.
    der_unit: Option<String>,
    min: Option<Expr>,
    /// `min_exclusive`: the minimum itself is refused (a mass > 0).
    min_exclusive: bool,
    max: Option<Expr>,
    nominal: Option<Expr>,
    /// `start = ...`: the field's value in the `Default` the derive then writes.
    start: Option<Expr>,
    state: bool,
    /// Computed by `Continuous::outputs` (a continuous output or local that is not a state).
    computed: bool,
    /// The time (causality independent), which the exporter sets.
    independent: bool,
    /// `depends_on = "..."`: what its row (or a state's derivative) depends on, narrowed.
    depends_on: Option<LitStr>,
}

/// Checks at compile time that `unit` is a unit of the Modelica/FMI syntax and `display`, if
/// given, a unit it converts to: the exporter declares both from the same parser.
fn check_units(unit: &LitStr, display: Option<&LitStr>) -> Result<()> {
    let parsed = parse_unit(&unit.value()).map_err(|e| Error::new(unit.span(), e.to_string()))?;
    if let Some(d) = display {
        let shown = parse_unit(&d.value()).map_err(|e| Error::new(d.span(), e.to_string()))?;
        parsed.display(&shown).map_err(|why| {
            Error::new(
                d.span(),
                not_a_display_unit(&d.value(), &unit.value(), &why),
            )
        })?;
    }
    Ok(())
}

/// The unit of a state's derivative when `der_unit` is not given: the state's unit per second,
/// written as an engineer would (`m/s` gives `m/s2`, `kg/m3` gives `kg/(m3.s)`).
fn derivative_unit(unit: &str) -> String {
    let Some((numerator, denominator)) = unit.split_once('/') else {
        return if unit == "1" {
            "1/s".into()
        } else {
            format!("{unit}/s")
        };
    };
    if denominator == "s" {
        return format!("{unit}2");
    }
    if let Some(n) = denominator
        .strip_prefix('s')
        .and_then(|e| e.parse::<i32>().ok())
    {
        return format!("{numerator}/s{}", n + 1);
    }
    let inner = denominator
        .strip_prefix('(')
        .and_then(|d| d.strip_suffix(')'))
        .unwrap_or(denominator);
    format!("{numerator}/({inner}.s)")
}

/// The rows of a field: itself, or one per element of an array (row-major), each named by the
/// FMI 2.0 convention with 1-based indices and reached by its Rust index.
fn array_elements(f: &FieldSpec) -> Vec<FieldSpec> {
    let ident = &f.ident;
    let element_ty = |ty: &Type| match ty {
        Type::Array(a) => (*a.elem).clone(),
        other => other.clone(),
    };
    match f.dims[..] {
        [] => vec![f.clone()],
        [n] => (0..n)
            .map(|i| FieldSpec {
                name: format!("{}[{}]", f.name, i + 1),
                access: quote!(#ident[#i]),
                ty: element_ty(&f.ty),
                dims: vec![],
                ..f.clone()
            })
            .collect(),
        [n, m] => (0..n)
            .flat_map(|i| (0..m).map(move |j| (i, j)))
            .map(|(i, j)| FieldSpec {
                name: format!("{}[{},{}]", f.name, i + 1, j + 1),
                access: quote!(#ident[#i][#j]),
                ty: element_ty(&element_ty(&f.ty)),
                dims: vec![],
                ..f.clone()
            })
            .collect(),
        _ => unreachable!("kind_and_dims takes vectors and matrices only"),
    }
}

/// Sets `slot` once, or says the key is repeated.
fn once<T>(slot: &mut Option<T>, value: T, key: &Ident) -> Result<()> {
    if slot.is_some() {
        return Err(Error::new(key.span(), format!("`{key}` is given twice")));
    }
    *slot = Some(value);
    Ok(())
}

fn parse_field(field: &syn::Field) -> Result<Option<FieldSpec>> {
    let Some(attr) = field.attrs.iter().find(|a| a.path().is_ident("variable")) else {
        return Ok(None);
    };
    let ident = field
        .ident
        .clone()
        .ok_or_else(|| Error::new(field.span(), "FmuModel needs named fields"))?;
    let (kind, dims) = kind_and_dims(&field.ty)?;
    let (mut causality, mut variability, mut initial) = (None, None, None);
    let (mut unit, mut der_unit, mut name) = (None::<LitStr>, None::<LitStr>, None::<LitStr>);
    let mut display_unit = None::<LitStr>;
    let (mut min, mut max, mut nominal) = (None, None, None);
    let mut state = None;
    let mut depends_on = None::<LitStr>;
    let (mut start, mut min_exclusive) = (None, None);
    attr.parse_nested_meta(|meta| {
        let key = meta
            .path
            .get_ident()
            .cloned()
            .ok_or_else(|| meta.error(format!("expected one of: {FIELD_KEYS}")))?;
        match key.to_string().as_str() {
            "causality" => {
                let v: Ident = meta.value()?.parse()?;
                once(&mut causality, choose(&v, "causality", CAUSALITIES)?, &key)
            }
            "variability" => {
                let v: Ident = meta.value()?.parse()?;
                once(
                    &mut variability,
                    choose(&v, "variability", VARIABILITIES)?,
                    &key,
                )
            }
            "initial" => {
                let v: Ident = meta.value()?.parse()?;
                once(&mut initial, choose(&v, "initial", INITIALS)?.1, &key)
            }
            "unit" => once(&mut unit, meta.value()?.parse()?, &key),
            "der_unit" => once(&mut der_unit, meta.value()?.parse()?, &key),
            "display_unit" => once(&mut display_unit, meta.value()?.parse()?, &key),
            "name" => once(&mut name, meta.value()?.parse()?, &key),
            "min" => once(&mut min, meta.value()?.parse::<Expr>()?, &key),
            "max" => once(&mut max, meta.value()?.parse::<Expr>()?, &key),
            "nominal" => once(&mut nominal, meta.value()?.parse::<Expr>()?, &key),
            "state" => once(&mut state, key.span(), &key),
            "depends_on" => once(&mut depends_on, meta.value()?.parse()?, &key),
            "start" => once(&mut start, meta.value()?.parse::<Expr>()?, &key),
            "min_exclusive" => once(&mut min_exclusive, key.span(), &key),
            other => Err(Error::new(
                key.span(),
                format!("unknown attribute `{other}`; expected one of: {FIELD_KEYS}"),
            )),
        }
    })?;
    let description = doc_of(&field.attrs);
    if description.is_empty() {
        return Err(Error::new(
            ident.span(),
            format!(
                "document `{ident}`: its doc comment (`/// ...`) is the variable's description"
            ),
        ));
    }
    let causality = causality.ok_or_else(|| {
        Error::new(
            attr.span(),
            format!(
                "`causality` is missing; expected one of: {}",
                CAUSALITIES
                    .iter()
                    .map(|c| c.0)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })?;
    let variability = match variability {
        Some(v) => v,
        None => {
            let default = match causality.0.as_str() {
                "parameter" | "calculated_parameter" => "fixed",
                _ if kind == Kind::Real => "continuous",
                _ => "discrete",
            };
            let variant = VARIABILITIES.iter().find(|c| c.0 == default).unwrap().1;
            (default.to_string(), Ident::new(variant, ident.span()))
        }
    };
    let allowed = allowed_variabilities(&causality.0);
    if !allowed.contains(&variability.0.as_str()) {
        return Err(Error::new(
            variability.1.span(),
            format!(
                "{} {} cannot be {}; FMI 2.0 allows: {}",
                if causality.0 == "input" || causality.0 == "output" {
                    "an"
                } else {
                    "a"
                },
                causality.0,
                variability.0,
                allowed.join(", ")
            ),
        ));
    }
    if kind != Kind::Real && variability.0 == "continuous" {
        return Err(Error::new(
            field.ty.span(),
            "only f64 (Real) variables can be continuous: give it `variability = discrete`",
        ));
    }
    match (kind, &unit) {
        (Kind::Real, None) => {
            return Err(Error::new(
                ident.span(),
                format!("`{ident}` needs a unit: `unit = \"m\"`, or `unit = \"1\"` if it has none"),
            ))
        }
        (Kind::Real, Some(u)) => check_units(u, display_unit.as_ref())?,
        (_, Some(u)) => {
            return Err(Error::new(
                u.span(),
                "only f64 (Real) variables have a unit",
            ))
        }
        (_, None) => {}
    }
    if let Some(d) = display_unit.as_ref().filter(|_| kind != Kind::Real) {
        return Err(Error::new(
            d.span(),
            "only f64 (Real) variables have a display unit",
        ));
    }
    if causality.0 == "independent" {
        let extra = [
            initial.as_ref().map(Ident::span),
            min.as_ref().map(Spanned::span),
            max.as_ref().map(Spanned::span),
            start.as_ref().map(Spanned::span),
            state,
            depends_on.as_ref().map(LitStr::span),
        ];
        if kind != Kind::Real {
            return Err(Error::new(
                field.ty.span(),
                "the independent variable (the time) is an f64",
            ));
        }
        if let Some(span) = extra.into_iter().flatten().next() {
            return Err(Error::new(
                span,
                "the independent variable is the time the exporter keeps: it takes only \
                 `unit`, `nominal` and `name`",
            ));
        }
    }
    let real_only = |e: &Option<Expr>, key: &str, ints_too: bool| match e {
        Some(e) if !(kind == Kind::Real || (ints_too && kind == Kind::Integer)) => Err(Error::new(
            e.span(),
            format!(
                "`{key}` is for {} variables",
                if ints_too { "f64 and i32" } else { "f64" }
            ),
        )),
        _ => Ok(()),
    };
    real_only(&min, "min", true)?;
    real_only(&max, "max", true)?;
    real_only(&nominal, "nominal", false)?;
    if let Some(span) = min_exclusive {
        if kind != Kind::Real || min.is_none() {
            return Err(Error::new(
                span,
                "`min_exclusive` refuses the minimum itself: it is for an f64 with a `min`",
            ));
        }
    }
    if let Some(span) = state {
        if kind != Kind::Real
            || variability.0 != "continuous"
            || !matches!(causality.0.as_str(), "output" | "local")
        {
            return Err(Error::new(
                span,
                "a state is a continuous f64 with causality output or local",
            ));
        }
    } else if let Some(d) = &der_unit {
        return Err(Error::new(d.span(), "`der_unit` is for states"));
    }
    let der_unit = match (&der_unit, &unit) {
        (_, _) if state.is_none() => None,
        (Some(d), _) => {
            check_units(d, None)?;
            Some(d.value())
        }
        (None, Some(u)) => {
            let derived = derivative_unit(&u.value());
            parse_unit(&derived).map_err(|e| {
                Error::new(
                    u.span(),
                    format!("the derivative of `{ident}` would be in {e}: give `der_unit`"),
                )
            })?;
            Some(derived)
        }
        (None, None) => None,
    };
    let calculated_parameter = causality.0 == "calculated_parameter";
    let computed = calculated_parameter
        || (state.is_none()
            && variability.0 == "continuous"
            && matches!(causality.0.as_str(), "output" | "local"));
    let independent = causality.0 == "independent";
    if computed {
        if let Some(i) = &initial {
            if i != "calculated" {
                return Err(Error::new(
                    i.span(),
                    format!(
                        "`{ident}` is computed by Continuous::outputs ({}): its initial is \
                         calculated",
                        if calculated_parameter {
                            "a calculated parameter"
                        } else {
                            "a continuous output or local that is not a state"
                        }
                    ),
                ));
            }
        }
    }
    if let Some(d) = &depends_on {
        if !(computed || state.is_some()) || calculated_parameter {
            return Err(Error::new(
                d.span(),
                "`depends_on` narrows what a computed output or a state's derivative depends \
                 on; a calculated parameter depends on the parameters, the other rows on nothing",
            ));
        }
    }
    Ok(Some(FieldSpec {
        name: name.map_or_else(|| ident.to_string(), |n| n.value()),
        access: quote!(#ident),
        ident,
        kind,
        ty: field.ty.clone(),
        dims,
        description,
        causality,
        variability,
        initial,
        unit,
        display_unit,
        der_unit,
        min,
        max,
        nominal,
        min_exclusive: min_exclusive.is_some(),
        start,
        state: state.is_some(),
        computed,
        independent,
        depends_on,
    }))
}

/// `#[fmu(...)]` on the struct.
#[derive(Default)]
struct StructSpec {
    model_identifier: Option<LitStr>,
    name: Option<LitStr>,
    version: Option<LitStr>,
    author: Option<LitStr>,
    start_time: Option<Expr>,
    stop_time: Option<Expr>,
    step_size: Option<Expr>,
    tolerance: Option<Expr>,
    event_indicators: Option<syn::LitInt>,
    own_stepper: Option<bool>,
    directional_derivatives: Option<bool>,
    /// The variant of `fmu_export::derive::Method`.
    solver: Option<Ident>,
}

fn parse_struct(attrs: &[Attribute]) -> Result<StructSpec> {
    let mut s = StructSpec::default();
    for attr in attrs.iter().filter(|a| a.path().is_ident("fmu")) {
        attr.parse_nested_meta(|meta| {
            let key = meta
                .path
                .get_ident()
                .cloned()
                .ok_or_else(|| meta.error(format!("expected one of: {STRUCT_KEYS}")))?;
            match key.to_string().as_str() {
                "model_identifier" => once(&mut s.model_identifier, meta.value()?.parse()?, &key),
                "name" => once(&mut s.name, meta.value()?.parse()?, &key),
                "version" => once(&mut s.version, meta.value()?.parse()?, &key),
                "author" => once(&mut s.author, meta.value()?.parse()?, &key),
                "start_time" => once(&mut s.start_time, meta.value()?.parse()?, &key),
                "stop_time" => once(&mut s.stop_time, meta.value()?.parse()?, &key),
                "step_size" => once(&mut s.step_size, meta.value()?.parse()?, &key),
                "tolerance" => once(&mut s.tolerance, meta.value()?.parse()?, &key),
                "event_indicators" => once(&mut s.event_indicators, meta.value()?.parse()?, &key),
                "stepper" => {
                    let v: Ident = meta.value()?.parse()?;
                    let own = match v.to_string().as_str() {
                        "builtin" => false,
                        "own" => true,
                        other => {
                            return Err(Error::new(
                                v.span(),
                                format!("unknown stepper `{other}`; expected one of: builtin, own"),
                            ))
                        }
                    };
                    once(&mut s.own_stepper, own, &key)
                }
                "directional_derivatives" => once(&mut s.directional_derivatives, true, &key),
                "solver" => {
                    let v: Ident = meta.value()?.parse()?;
                    let choice = choose(&v, "solver", SOLVERS)?.1;
                    once(&mut s.solver, choice, &key)
                }
                other => Err(Error::new(
                    key.span(),
                    format!("unknown attribute `{other}`; expected one of: {STRUCT_KEYS}"),
                )),
            }
        })?;
    }
    Ok(s)
}

fn opt<T: quote::ToTokens>(e: &Option<T>) -> Tokens {
    match e {
        Some(e) => quote!(::core::option::Option::Some(#e)),
        None => quote!(::core::option::Option::None),
    }
}

fn expand(input: &DeriveInput) -> Result<Tokens> {
    let ty = &input.ident;
    if !input.generics.params.is_empty() {
        return Err(Error::new(
            input.generics.span(),
            "FmuModel cannot be derived for a generic struct: an FMU is one concrete model",
        ));
    }
    let Data::Struct(data) = &input.data else {
        return Err(Error::new(
            ty.span(),
            "FmuModel is derived for a struct with named fields",
        ));
    };
    let Fields::Named(named) = &data.fields else {
        return Err(Error::new(
            ty.span(),
            "FmuModel is derived for a struct with named fields",
        ));
    };
    let mut errors = Errors::default();
    let spec = parse_struct(&input.attrs).map_err(|e| errors.push(e)).ok();
    let description = doc_of(&input.attrs);
    if description.is_empty() {
        errors.push(Error::new(
            ty.span(),
            format!("document `{ty}`: its doc comment is the FMU's description"),
        ));
    }
    let mut fields = vec![];
    for f in &named.named {
        match parse_field(f) {
            Ok(Some(s)) => fields.push(s),
            Ok(None) => {}
            Err(e) => errors.push(e),
        }
    }
    errors.finish()?;
    let spec = spec.expect("parsed without an error");
    // An array field is one row per element, named as FMI 2.0 names them: `T[1]` ... `T[8]`,
    // `A[1,2]`; a name in `depends_on` may stand for the whole array.
    let mut arrays: Vec<(String, Vec<String>)> = vec![];
    let fields: Vec<FieldSpec> = fields
        .into_iter()
        .flat_map(|f| {
            let elements = array_elements(&f);
            if !f.dims.is_empty() {
                arrays.push((
                    f.name.clone(),
                    elements.iter().map(|e| e.name.clone()).collect(),
                ));
            }
            elements
        })
        .collect();
    if fields.is_empty() {
        return Err(Error::new(
            ty.span(),
            "an FMU needs variables: mark fields with #[variable(causality = ..., ...)]",
        ));
    }
    for (i, a) in fields.iter().enumerate() {
        if let Some(b) = fields[..i].iter().find(|b| b.name == a.name) {
            return Err(Error::new(
                a.ident.span(),
                format!("the name `{}` is also `{}`'s", a.name, b.ident),
            ));
        }
    }
    let mut times = fields.iter().filter(|f| f.independent);
    let time_field = times.next().map(|f| f.ident.clone());
    if let Some(second) = times.next() {
        return Err(Error::new(
            second.ident.span(),
            "FMI 2.0 allows one independent variable (the time)",
        ));
    }
    let states: Vec<&FieldSpec> = fields.iter().filter(|f| f.state).collect();
    let n_states = states.len();
    let own_stepper = spec.own_stepper.unwrap_or(false);
    if n_states == 0 && !own_stepper {
        return Err(Error::new(
            ty.span(),
            "nothing to integrate: mark the state fields `state`, or step the model yourself \
             with #[fmu(stepper = own)]",
        ));
    }

    // What a computed row depends on: every input, state and parameter (the conservative default).
    let known_names: Vec<&str> = fields
        .iter()
        .filter(|f| f.state || matches!(f.causality.0.as_str(), "input" | "parameter"))
        .map(|f| f.name.as_str())
        .collect();
    let dependencies = |names: &[&str]| {
        let names = names.iter();
        quote!(&[#((#names, ::fmu_export::DependencyKind::Dependent)),*])
    };
    let knowns = dependencies(&known_names);
    let parameters: Vec<&str> = fields
        .iter()
        .filter(|f| f.causality.0 == "parameter")
        .map(|f| f.name.as_str())
        .collect();
    let varying: Vec<&str> = known_names
        .iter()
        .copied()
        .filter(|n| !parameters.contains(n))
        .collect();
    // A narrowed list of states and inputs, checked against what there is to depend on. The
    // parameters stay in it: a row's value at initialization may depend on any of them, and
    // counting one too many costs a host nothing but a call.
    let narrowed = |f: &FieldSpec| -> Result<Option<Tokens>> {
        let Some(list) = &f.depends_on else {
            return Ok(None);
        };
        let text = list.value();
        let names: Vec<&str> = text
            .split(',')
            .map(str::trim)
            .filter(|n| !n.is_empty())
            .flat_map(|n| match arrays.iter().find(|a| a.0 == n) {
                Some((_, elements)) => elements.iter().map(String::as_str).collect(),
                None => vec![n],
            })
            .collect();
        if let Some(bad) = names.iter().find(|n| !varying.contains(n)) {
            return Err(Error::new(
                list.span(),
                format!(
                    "`{bad}` is not a state or input of this model (the parameters are always \
                     counted); it has: {}",
                    varying.join(", ")
                ),
            ));
        }
        let all: Vec<&str> = names.iter().chain(&parameters).copied().collect();
        Ok(Some(dependencies(&all)))
    };
    let mut rows = vec![];
    for f in &fields {
        let (access, name, description) = (&f.access, &f.name, &f.description);
        let (causality, variability) = (&f.causality.1, &f.variability.1);
        let initial = match &f.initial {
            Some(i) => quote!(::core::option::Option::Some(::fmu_export::Initial::#i)),
            None if f.state => quote!(::core::option::Option::Some(::fmu_export::Initial::Exact)),
            None => quote!(::core::option::Option::None),
        };
        // Parameters, inputs and states are set by the host, and so is the start of any other
        // variable that has one (a discrete output's initial mode); the model computes the rest.
        let settable = f.state
            || matches!(f.causality.0.as_str(), "parameter" | "input")
            || f.initial.as_ref().is_some_and(|i| i != "Calculated");
        let initial = if f.computed && f.initial.is_none() {
            quote!(::core::option::Option::Some(
                ::fmu_export::Initial::Calculated
            ))
        } else {
            initial
        };
        let start = quote!(::fmu_export::derive::start(
            ::fmu_export::Causality::#causality,
            ::fmu_export::Variability::#variability,
            #initial,
        ));
        let depends = if f.state {
            quote!(&[(#name, ::fmu_export::DependencyKind::Constant)])
        } else if f.causality.0 == "calculated_parameter" {
            dependencies(&parameters)
        } else if f.computed {
            narrowed(f)?.unwrap_or_else(|| quote!(KNOWNS))
        } else if matches!(f.causality.0.as_str(), "output" | "local") {
            // Changes only at events: on everything, as the conservative default.
            quote!(KNOWNS)
        } else {
            quote!(&[])
        };
        // The setter, for what the host sets: (the value's type, how it is stored).
        let (value_type, store) = match f.kind {
            Kind::Real => (quote!(f64), quote!(v)),
            Kind::Integer => (quote!(i32), quote!(v)),
            Kind::Boolean => (quote!(bool), quote!(v)),
            Kind::String => (quote!(&str), quote!(v.to_string())),
            // The exporter has refused a value that is no item already.
            Kind::Enumeration => {
                let field_ty = &f.ty;
                let refused = format!("'{}' = {{v}} is no item of its enumeration", f.name);
                (
                    quote!(i32),
                    quote!(match <#field_ty as ::fmu_export::FmuEnum>::from_value(v) {
                        ::core::option::Option::Some(item) => item,
                        ::core::option::Option::None => {
                            return ::core::result::Result::Err(::fmu_export::ModelError(
                                ::std::format!(#refused),
                            ))
                        }
                    }),
                )
            }
        };
        // What the outputs are computed from changed: compute them.
        let set = if settable {
            quote!(::core::option::Option::Some(|m: &mut #ty, v: #value_type| {
                m.#access = #store;
                ::fmu_export::derive::Continuous::outputs(m);
                ::core::result::Result::Ok(())
            }))
        } else {
            quote!(::core::option::Option::None)
        };
        let (min, max, nominal) = (opt(&f.min), opt(&f.max), opt(&f.nominal));
        let min_exclusive = f.min_exclusive;
        let value = match f.kind {
            Kind::Real => {
                let unit = f.unit.as_ref().unwrap();
                let display_unit = opt(&f.display_unit);
                quote!(::fmu_export::Value::Real {
                    unit: #unit,
                    display_unit: #display_unit,
                    start: #start.then_some(defaults.#access),
                    min: #min,
                    min_exclusive: #min_exclusive,
                    max: #max,
                    nominal: #nominal,
                    get: |m: &#ty| m.#access,
                    set: #set,
                })
            }
            Kind::Enumeration => {
                let field_ty = &f.ty;
                quote!(::fmu_export::Value::Integer {
                    enumeration: ::core::option::Option::Some(
                        <#field_ty as ::fmu_export::FmuEnum>::TYPE,
                    ),
                    start: #start.then(|| {
                        <#field_ty as ::fmu_export::FmuEnum>::to_value(defaults.#access)
                    }),
                    min: ::core::option::Option::None,
                    max: ::core::option::Option::None,
                    get: |m: &#ty| <#field_ty as ::fmu_export::FmuEnum>::to_value(m.#access),
                    set: #set,
                })
            }
            Kind::Integer => quote!(::fmu_export::Value::Integer {
                enumeration: ::core::option::Option::None,
                start: #start.then_some(defaults.#access),
                min: #min,
                max: #max,
                get: |m: &#ty| m.#access,
                set: #set,
            }),
            Kind::Boolean => quote!(::fmu_export::Value::Boolean {
                start: #start.then_some(defaults.#access),
                get: |m: &#ty| m.#access,
                set: #set,
            }),
            Kind::String => quote!(::fmu_export::Value::String {
                start: #start.then(|| ::fmu_export::derive::static_text(&defaults.#access)),
                get: |m: &#ty| m.#access.clone(),
                set: #set,
            }),
        };
        rows.push(quote!(::fmu_export::Variable {
            name: #name,
            description: #description,
            causality: ::fmu_export::Causality::#causality,
            variability: ::fmu_export::Variability::#variability,
            initial: #initial,
            value: #value,
            depends_on: #depends,
            derivative_of: ::core::option::Option::None,
        }));
    }
    let der_units: Vec<String> = states
        .iter()
        .map(|f| f.der_unit.clone().unwrap_or_default())
        .collect();
    // Each state's derivative row, `der(x)`.
    let derivative_names: Vec<String> = states.iter().map(|f| format!("der({})", f.name)).collect();
    for (i, ((f, unit), der_name)) in states
        .iter()
        .zip(&der_units)
        .zip(&derivative_names)
        .enumerate()
    {
        let depends = narrowed(f)?.unwrap_or_else(|| quote!(KNOWNS));
        let name = &f.name;
        let description = format!("Time derivative of {name}");
        rows.push(quote!(::fmu_export::Variable {
            name: #der_name,
            description: #description,
            causality: ::fmu_export::Causality::Local,
            variability: ::fmu_export::Variability::Continuous,
            initial: ::core::option::Option::None,
            value: ::fmu_export::Value::Real {
                unit: #unit,
                display_unit: ::core::option::Option::None,
                start: ::core::option::Option::None,
                min: ::core::option::Option::None,
                min_exclusive: false,
                max: ::core::option::Option::None,
                nominal: ::core::option::Option::None,
                get: |m: &#ty| ::fmu_export::derive::derivative::<#ty, #n_states>(m, #i),
                set: ::core::option::Option::None,
            },
            depends_on: #depends,
            derivative_of: ::core::option::Option::Some(#name),
        }));
    }
    // The rows' names in table order, for the author's partial derivatives by name.
    let row_names: Vec<String> = fields
        .iter()
        .map(|f| f.name.clone())
        .chain(derivative_names.iter().cloned())
        .collect();
    let state_names: Vec<&String> = states.iter().map(|f| &f.name).collect();
    let state_idents: Vec<&Tokens> = states.iter().map(|f| &f.access).collect();
    let indices: Vec<usize> = (0..n_states).collect();
    // The rows of the states and of the continuous Real inputs (each element of an array its
    // own), in table order: the order the exporter gives the input rates in.
    let state_rows: Vec<usize> = (0..fields.len()).filter(|&i| fields[i].state).collect();
    let is_input = |f: &FieldSpec| {
        f.causality.0 == "input" && f.kind == Kind::Real && f.variability.0 == "continuous"
    };
    let input_rows: Vec<usize> = (0..fields.len())
        .filter(|&i| is_input(&fields[i]))
        .collect();
    let input_idents: Vec<&Tokens> = input_rows.iter().map(|&i| &fields[i].access).collect();
    let n_inputs = input_rows.len();
    let input_indices: Vec<usize> = (0..n_inputs).collect();
    let is_continuous_output = |f: &FieldSpec| {
        f.causality.0 == "output" && f.kind == Kind::Real && f.variability.0 == "continuous"
    };
    // Output derivatives where every continuous output has an exact one: a state's derivative,
    // or a computed output's through the author's exact partial derivatives.
    let output_derivatives = fields.iter().any(is_continuous_output)
        && (spec.directional_derivatives.unwrap_or(false)
            || fields
                .iter()
                .filter(|f| is_continuous_output(f))
                .all(|f| f.state));

    let model_identifier = spec
        .model_identifier
        .clone()
        .unwrap_or_else(|| LitStr::new(&ty.to_string(), ty.span()));
    let name = spec
        .name
        .clone()
        .unwrap_or_else(|| model_identifier.clone());
    let version = spec
        .version
        .as_ref()
        .map_or_else(|| quote!(env!("CARGO_PKG_VERSION")), |v| quote!(#v));
    let author = spec
        .author
        .as_ref()
        .map_or_else(|| quote!(env!("CARGO_PKG_AUTHORS")), |v| quote!(#v));
    let time = |e: &Option<Expr>, default: f64| match e {
        Some(e) => quote!(#e),
        None => quote!(#default),
    };
    let start_time = time(&spec.start_time, 0.0);
    let stop_time = time(&spec.stop_time, 1.0);
    let step_size = time(&spec.step_size, 1e-3);
    let tolerance = time(&spec.tolerance, 1e-8);
    let indicators: usize = match &spec.event_indicators {
        Some(n) => n.base10_parse()?,
        None => 0,
    };
    let html = format!("<h2>The model</h2>\n<p>{}</p>\n", escape_html(&description));
    let directional_derivatives = spec.directional_derivatives.unwrap_or(false);
    // With a time field: the solver sets it at every evaluation, the exporter whenever the FMU's
    // time changes, and the outputs follow.
    let (set_time_field, set_time_hook) = match &time_field {
        Some(t) => (
            quote!(
                fn set_time(&mut self, time: f64) {
                    self.#t = time;
                }
            ),
            quote!(
                fn set_time(&mut self, time: f64) {
                    ::fmu_export::derive::States::set_time(self, time);
                    ::fmu_export::derive::Continuous::outputs(self);
                }
            ),
        ),
        None => (quote!(), quote!()),
    };
    let method = spec
        .solver
        .clone()
        .unwrap_or_else(|| Ident::new("Dopri5", ty.span()));
    if let (Some(solver), true) = (&spec.solver, own_stepper) {
        return Err(Error::new(
            solver.span(),
            "`solver` chooses the built-in solver, which `stepper = own` replaces: give one",
        ));
    }
    let (do_step, solve_step, experiment_tolerance) = if own_stepper {
        (
            quote!(
                ::fmu_export::derive::OwnStepper::step(self, time, step, input_rates)?;
                ::fmu_export::derive::Continuous::outputs(self);
                ::core::result::Result::Ok(())
            ),
            quote!(),
            quote!(::core::option::Option::None),
        )
    } else {
        (
            // One call of the solver: the step without a host's tolerance is solve_step's.
            quote!(::fmu_export::FmuModel::solve_step(
                self,
                time,
                step,
                input_rates,
                None,
                &mut ::fmu_export::SolverMemory::default(),
            )),
            quote!(
                fn solve_step(
                    &mut self,
                    time: f64,
                    step: f64,
                    input_rates: &[f64],
                    tolerance: ::core::option::Option<f64>,
                    memory: &mut ::fmu_export::SolverMemory,
                ) -> ::fmu_export::ModelResult {
                    let tolerance = tolerance.unwrap_or(#tolerance);
                    ::fmu_export::derive::solve::<Self, #n_states, #n_inputs>(
                        self,
                        time,
                        step,
                        input_rates,
                        tolerance,
                        memory,
                    )
                }
            ),
            quote!(::core::option::Option::Some(#tolerance)),
        )
    };
    let info = format_ident!("__FMU_INFO_{}", ty.to_string().to_uppercase());
    // With a `start` on any field, the derive writes `Default`: those starts, and the type's own
    // default for every other field.
    let default_impl = if fields.iter().any(|f| f.start.is_some()) {
        let inits = named.named.iter().map(|field| {
            let ident = field.ident.as_ref();
            let start = fields
                .iter()
                .find(|f| Some(&f.ident) == ident)
                .and_then(|f| f.start.as_ref());
            let enumeration = fields
                .iter()
                .find(|f| Some(&f.ident) == ident && f.kind == Kind::Enumeration);
            match (start, enumeration) {
                (Some(e), _) => quote!(#ident: ::core::convert::Into::into(#e)),
                // An enumeration without a start starts at its first item.
                (None, Some(f)) => {
                    let field_ty = &f.ty;
                    quote!(#ident: <#field_ty as ::fmu_export::FmuEnum>::FIRST)
                }
                (None, None) => quote!(#ident: ::core::default::Default::default()),
            }
        });
        quote!(
            impl ::core::default::Default for #ty {
                fn default() -> Self {
                    #ty { #(#inits),* }
                }
            }
        )
    } else {
        quote!()
    };

    Ok(quote! {
        #default_impl

        const _: () = {
            const KNOWNS: &[(&str, ::fmu_export::DependencyKind)] = #knowns;
            static #info: ::fmu_export::Once<::fmu_export::ModelInfo<#ty>> = ::fmu_export::Once::new();

            impl ::fmu_export::derive::States for #ty {
                const COUNT: usize = #n_states;
                const METHOD: ::fmu_export::derive::Method = ::fmu_export::derive::Method::#method;
                const INDICATORS: usize = #indicators;
                const STATE_NAMES: &'static [&'static str] = &[#(#state_names),*];
                const DERIVATIVE_NAMES: &'static [&'static str] = &[#(#derivative_names),*];
                const EXACT_PARTIALS: bool = #directional_derivatives;
                fn states(&self, out: &mut [f64]) {
                    #(out[#indices] = self.#state_idents;)*
                }
                fn set_states(&mut self, x: &[f64]) {
                    #(self.#state_idents = x[#indices];)*
                }
                fn inputs(&self, out: &mut [f64]) {
                    #(out[#input_indices] = self.#input_idents;)*
                }
                fn set_inputs(&mut self, u: &[f64]) {
                    #(self.#input_idents = u[#input_indices];)*
                }
                #set_time_field
            }

            impl ::fmu_export::FmuModel for #ty {
                fn info() -> &'static ::fmu_export::ModelInfo<Self> {
                    #info.get_or_init(|| {
                        let defaults = <#ty as ::core::default::Default>::default();
                        ::fmu_export::ModelInfo {
                            model_name: #name,
                            model_identifier: #model_identifier,
                            description: #description,
                            author: #author,
                            version: #version,
                            default_experiment: ::fmu_export::Experiment {
                                start_time: #start_time,
                                stop_time: #stop_time,
                                step_size: #step_size,
                                tolerance: #experiment_tolerance,
                            },
                            variables: vec![#(#rows),*],
                            documentation_html: #html,
                            capabilities: ::fmu_export::Capabilities {
                                event_indicators: #indicators,
                                directional_derivatives: #directional_derivatives,
                                solver_statistics: !#own_stepper,
                                // The built-in solver ramps them; an own stepper is given the
                                // rates, but whether it uses them is the author's.
                                interpolates_inputs: !#own_stepper && #n_inputs > 0,
                                output_derivatives: #output_derivatives,
                            },
                            derived: ::core::default::Default::default(),
                        }
                    })
                }

                // A derived model starts from its Default: no file of the FMU's.
                const READS_RESOURCES: bool = false;

                fn instantiate(
                    _resources: ::core::option::Option<&::std::path::Path>,
                ) -> ::fmu_export::ModelResult<Self> {
                    let mut m = <#ty as ::core::default::Default>::default();
                    ::fmu_export::derive::Continuous::outputs(&mut m);
                    ::core::result::Result::Ok(m)
                }

                fn update(&mut self) -> ::fmu_export::ModelResult {
                    ::fmu_export::derive::Continuous::check(self)?;
                    ::fmu_export::derive::Continuous::outputs(self);
                    ::core::result::Result::Ok(())
                }

                fn do_step(
                    &mut self,
                    time: f64,
                    step: f64,
                    input_rates: &[f64],
                ) -> ::fmu_export::ModelResult {
                    #do_step
                }

                #solve_step
                #set_time_hook

                fn partial_derivative(&self, unknown: usize, known: usize) -> f64 {
                    const NAMES: &[&str] = &[#(#row_names),*];
                    ::fmu_export::derive::Continuous::partial_derivative(
                        self,
                        NAMES[unknown],
                        NAMES[known],
                    )
                }

                fn output_rate(&self, output: usize, input_rates: &[f64]) -> f64 {
                    const NAMES: &[&str] = &[#(#row_names),*];
                    ::fmu_export::derive::output_rate::<Self, #n_states>(
                        self,
                        output,
                        NAMES,
                        &[#(#state_rows),*],
                        &[#(#input_rows),*],
                        input_rates,
                    )
                }

                fn event_indicator(&self, i: usize) -> f64 {
                    ::fmu_export::derive::indicator::<#ty, #indicators>(self, i)
                }

                fn event_update(&mut self, time: f64) -> ::fmu_export::ModelResult<bool> {
                    let changed = ::fmu_export::derive::Continuous::on_event(self, time);
                    ::fmu_export::derive::Continuous::outputs(self);
                    ::core::result::Result::Ok(changed)
                }

                fn next_time_event(&self, time: f64) -> ::core::option::Option<f64> {
                    ::fmu_export::derive::Continuous::next_time_event(self, time)
                }

                fn save(&self, out: &mut ::fmu_export::bytes::Writer) {
                    ::fmu_export::derive::save_serde(self, out)
                }

                fn restore(
                    reader: &mut ::fmu_export::bytes::Reader<'_>,
                    _resources: ::core::option::Option<&::std::path::Path>,
                ) -> ::fmu_export::ModelResult<Self> {
                    ::fmu_export::derive::restore_serde(reader)
                }
            }
        };
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The guide's attribute reference names every attribute the derive accepts, and every choice.
    #[test]
    fn the_guide_describes_every_attribute() {
        let guide = include_str!("../../docs/export-your-own-model.md");
        let choices = [CAUSALITIES, VARIABILITIES, INITIALS]
            .iter()
            .flat_map(|c| c.iter().map(|(name, _)| *name))
            .collect::<Vec<_>>();
        for key in FIELD_KEYS.split(", ").chain(STRUCT_KEYS.split(", ")) {
            assert!(
                guide.contains(&format!("| `{key}")) || guide.contains(&format!("`, `{key}")),
                "the guide's attribute reference lacks `{key}`"
            );
        }
        let solvers = SOLVERS.iter().map(|(name, _)| name);
        for choice in choices.iter().chain(&["builtin", "own"]).chain(solvers) {
            assert!(
                guide.contains(&format!(" {choice} \\|"))
                    || guide.contains(&format!("\\| {choice}`")),
                "the guide does not list `{choice}`"
            );
        }
    }
}
