//! The Rust items of a compiled model: the model type, its parameter struct, its metadata and the
//! implementations of `mbody::core::Model` and `mbody::core::derivatives::ParameterDerivatives`
//! with one generated method per function of the table in `functions.rs`.

use crate::emit::{Emitted, Leaves, emit, float, var};
use crate::equations::Equations;
use crate::functions::{Arg, Function};
use crate::info::{self, Info};
use crate::lower::{ConstraintKind, Drawing, Model, Quantity};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// Where the model text came from, for rebuild tracking and messages.
pub struct Source<'a> {
    /// As named in the macro call, or `<inline>`.
    pub name: &'a str,
    /// Absolute path of the model file, if it is a file.
    pub path: Option<&'a str>,
}

fn s(v: &str) -> Literal {
    Literal::string(v)
}

/// `String::from("…")`.
fn owned(v: &str) -> TokenStream {
    let v = s(v);
    quote! { ::std::string::String::from(#v) }
}

fn symbols(list: &[info::Symbol]) -> TokenStream {
    let items = list.iter().map(|p| {
        let (name, unit, si, doc) = (
            owned(&p.name),
            owned(&p.unit),
            owned(&p.si_unit),
            owned(&p.doc),
        );
        let d = float(p.default);
        let range = match p.range {
            Some((lo, hi)) => {
                let (lo, hi) = (float(lo), float(hi));
                quote! { ::core::option::Option::Some((#lo, #hi)) }
            }
            None => quote! { ::core::option::Option::None },
        };
        quote! {
            ::mbody::core::Symbol {
                name: #name, unit: #unit, si_unit: #si, doc: #doc, default: #d, range: #range
            }
        }
    });
    quote! { ::std::vec![#(#items),*] }
}

/// The expression that builds the model's `ModelInfo` from [`Info`].
fn model_info(info: &Info) -> TokenStream {
    let name = owned(&info.name);
    let description = owned(&info.description);
    let source = owned(&info.source);
    let params = symbols(&info.params);
    let coords = symbols(&info.coordinates);
    let inputs = symbols(&info.inputs);
    let bodies = info.bodies.iter().map(|b| {
        let bn = owned(&b.name);
        let centre = Literal::usize_unsuffixed(b.centre);
        let own = b.own_coordinates.iter().map(|c| owned(c));
        let angle = match &b.angle_coordinate {
            Some(c) => {
                let c = owned(c);
                quote! { ::core::option::Option::Some(#c) }
            }
            None => quote! { ::core::option::Option::None },
        };
        quote! {
            ::mbody::core::BodyInfo { name: #bn, centre: #centre, own_coordinates: ::std::vec![#(#own),*], angle_coordinate: #angle }
        }
    });
    let constraints = info.constraints.iter().map(|c| {
        let bn = owned(&c.body);
        let kind = match c.kind {
            ConstraintKind::Pin => quote! { Pin },
            ConstraintKind::Slider => quote! { Slider },
            ConstraintKind::Rolling => quote! { Rolling },
            ConstraintKind::Free | ConstraintKind::Explicit => quote! { Explicit },
        };
        let count = Literal::usize_unsuffixed(c.count);
        let d = owned(&c.description);
        quote! {
            ::mbody::core::Constraint { body: #bn, kind: ::mbody::core::ConstraintKind::#kind, count: #count, description: #d }
        }
    });
    let points = info.points.iter().map(|p| {
        let (pn, bn) = (owned(&p.name), owned(&p.body));
        quote! { ::mbody::core::PointInfo { name: #pn, body: #bn } }
    });
    let drawings = info.drawings.iter().map(|d| match d {
        Drawing::Line(ix) => {
            let ix = ix.iter().map(|&i| Literal::usize_unsuffixed(i));
            quote! { ::mbody::core::Drawing::Line(::std::vec![#(#ix),*]) }
        }
        Drawing::Circle {
            centre,
            radius_param,
            body,
        } => {
            let (c, r, b) = (
                Literal::usize_unsuffixed(*centre),
                Literal::usize_unsuffixed(*radius_param),
                Literal::usize_unsuffixed(*body),
            );
            quote! { ::mbody::core::Drawing::Circle { centre: #c, radius_param: #r, body: #b } }
        }
    });
    let contacts = info.contacts.iter().map(|c| owned(c));
    let energy = info.energy_terms.iter().map(|t| {
        let (k, e, f) = (owned(t.kind), owned(&t.element), owned(&t.formula));
        quote! { ::mbody::core::EnergyTerm { kind: #k, element: #e, formula: #f } }
    });
    let counts = info.op_counts.iter().map(|(f, c)| {
        let (f, c) = (owned(f), Literal::usize_unsuffixed(*c));
        quote! { ::mbody::core::OpCount { function: #f, operations: #c } }
    });
    let loops = info.loops.iter().map(|l| {
        let ln = owned(&l.name);
        let kind = match l.kind {
            crate::loops::Kind::Pin => quote! { Pin },
            crate::loops::Kind::Slider => quote! { Slider },
            crate::loops::Kind::Constraint => quote! { Constraint },
        };
        let bodies = l.bodies.iter().map(|b| owned(b));
        let (first, eqs) = (
            Literal::usize_unsuffixed(l.first),
            Literal::usize_unsuffixed(l.equations),
        );
        quote! {
            ::mbody::core::LoopInfo { name: #ln, kind: ::mbody::core::LoopKind::#kind, bodies: ::std::vec![#(#bodies),*], first: #first, equations: #eqs }
        }
    });
    let rank = Literal::usize_unsuffixed(info.independent_constraints);
    let kinds = info.param_kinds.iter().map(|k| match k {
        None => quote! { ::core::option::Option::None },
        Some(q) => {
            let v = match q {
                Quantity::Mass => quote! { Mass },
                Quantity::Inertia => quote! { Inertia },
                Quantity::Stiffness => quote! { Stiffness },
                Quantity::Damping => quote! { Damping },
            };
            quote! { ::core::option::Option::Some(::mbody::core::validate::ParamKind::#v) }
        }
    });
    quote! {
        ::mbody::core::ModelInfo {
            name: #name,
            description: #description,
            source: #source,
            params: #params,
            coordinates: #coords,
            inputs: #inputs,
            bodies: ::std::vec![#(#bodies),*],
            constraints: ::std::vec![#(#constraints),*],
            points: ::std::vec![#(#points),*],
            drawings: ::std::vec![#(#drawings),*],
            contacts: ::std::vec![#(#contacts),*],
            energy_terms: ::std::vec![#(#energy),*],
            op_counts: ::std::vec![#(#counts),*],
            loops: ::std::vec![#(#loops),*],
            independent_constraints: #rank,
            param_kinds: ::std::vec![#(#kinds),*],
        }
    }
}

/// The argument list of a generated function, and the statements that bind its leaves.
struct Signature {
    n: usize,
    m: usize,
    /// Constraint equations.
    r: usize,
}

impl Signature {
    /// `let &[q_0, _, q_2] = q else { return Err(..) };` for the elements the code reads.
    fn bind(&self, name: &str, used: &[bool], len: usize) -> TokenStream {
        let arg = format_ident!("{}", name);
        // The multipliers are an argument of their own, the rest fields of the state.
        let field = if name == Arg::Lambda.name() {
            quote! { #arg }
        } else {
            quote! { s.#arg }
        };
        let pats = (0..len).map(|k| {
            if used.get(k).copied().unwrap_or(false) {
                var(name, k as u16)
            } else {
                quote! { _ }
            }
        });
        let lit = Literal::usize_unsuffixed(len);
        quote! {
            let &[#(#pats),*] = #field else {
                return Err(::mbody::core::SizeError { argument: #name, expected: #lit, found: #field.len() });
            };
        }
    }

    fn bind_all(&self, e: &Emitted, args: &[Arg]) -> TokenStream {
        let mut t = TokenStream::new();
        for &a in args {
            let (used, len) = match a {
                Arg::T => {
                    t.extend(quote! { let t = s.t; });
                    continue;
                }
                Arg::Q => (&e.uses.q, self.n),
                Arg::Qd => (&e.uses.qd, self.n),
                Arg::U => (&e.uses.u, self.m),
                Arg::Ud => (&e.uses.ud, self.m),
                Arg::Lambda => (&e.uses.lambda, self.r),
            };
            t.extend(self.bind(a.name(), used, len));
        }
        t
    }
}

/// The body of a function that writes `outputs` into `out`.
fn array_fn(sig: &Signature, e: &Emitted, args: &[Arg]) -> TokenStream {
    let binds = sig.bind_all(e, args);
    let len = Literal::usize_unsuffixed(e.outputs.len());
    let body = &e.body;
    let stores = e.outputs.iter().enumerate().filter_map(|(k, o)| {
        if e.zero[k] {
            return None;
        }
        let k = Literal::usize_unsuffixed(k);
        Some(quote! { out[#k] = #o; })
    });
    quote! {
        #binds
        let found = out.len();
        let out: &mut [f64; #len] = match out.try_into() {
            Ok(o) => o,
            Err(_) => return Err(::mbody::core::SizeError { argument: "out", expected: #len, found }),
        };
        #body
        *out = [0.0; #len];
        #(#stores)*
        Ok(())
    }
}

fn scalar_fn(sig: &Signature, e: &Emitted, args: &[Arg]) -> TokenStream {
    let binds = sig.bind_all(e, args);
    let body = &e.body;
    let o = &e.outputs[0];
    quote! {
        #binds
        #body
        Ok(#o)
    }
}

/// The `Model` method of one function: its name and the state fields it reads from the table,
/// its body from the graph. The fields it reads are bound (and their lengths checked) first.
fn method(sig: &Signature, e: &Emitted, f: Function, params_ty: &syn::Ident) -> TokenStream {
    let name = format_ident!("{}", f.name());
    if f.is_scalar() {
        let body = scalar_fn(sig, e, f.args());
        quote! {
            fn #name(&self, p: &#params_ty, s: &::mbody::core::State, _: &mut ()) -> ::core::result::Result<f64, ::mbody::core::SizeError> {
                #body
            }
        }
    } else if f.args().contains(&Arg::Lambda) {
        let body = array_fn(sig, e, f.args());
        quote! {
            fn #name(&self, p: &#params_ty, s: &::mbody::core::State, lambda: &[f64], _: &mut (), out: &mut [f64]) -> ::core::result::Result<(), ::mbody::core::SizeError> {
                #body
            }
        }
    } else {
        let body = array_fn(sig, e, f.args());
        quote! {
            fn #name(&self, p: &#params_ty, s: &::mbody::core::State, _: &mut (), out: &mut [f64]) -> ::core::result::Result<(), ::mbody::core::SizeError> {
                #body
            }
        }
    }
}

/// The `Model` methods of the table laws: their measured ranges and their arguments.
fn table_methods(
    m: &Model,
    sig: &Signature,
    leaves: &Leaves,
    params_ty: &syn::Ident,
) -> TokenStream {
    if m.table_uses.is_empty() {
        return TokenStream::new();
    }
    let ids: Vec<_> = m.table_uses.iter().map(|u| u.argument).collect();
    let e = emit(&m.graph, &ids, leaves);
    let body = array_fn(sig, &e, &[Arg::T, Arg::Q, Arg::Qd, Arg::U, Arg::Ud]);
    let ranges = m.table_uses.iter().map(|u| {
        let (table, element, unit) = (s(&u.table), s(&u.element), s(&u.unit));
        let (min, max) = (float(u.range.0), float(u.range.1));
        quote! {
            ::mbody::core::table::TableRange {
                table: ::std::string::String::from(#table),
                element: ::std::string::String::from(#element),
                min: #min,
                max: #max,
                unit: ::std::string::String::from(#unit),
            }
        }
    });
    quote! {
        fn table_ranges(&self) -> ::std::vec::Vec<::mbody::core::table::TableRange> {
            ::std::vec![#(#ranges),*]
        }

        fn table_arguments(&self, p: &#params_ty, s: &::mbody::core::State, _: &mut (), out: &mut [f64]) -> ::core::result::Result<(), ::mbody::core::SizeError> {
            #body
        }
    }
}

/// All items of a compiled model.
pub fn generate(m: &Model, eq: &Equations, source: &Source) -> TokenStream {
    let n = m.coords.len();
    let ni = m.inputs.len();
    let r = m.loops.phi.len();
    let sig = Signature { n, m: ni, r };
    let ty = format_ident!("{}", m.name);
    let params_ty = format_ident!("{}Params", m.name);
    let fields: Vec<syn::Ident> = m
        .params
        .iter()
        .map(|p| format_ident!("{}", p.name))
        .collect();
    // Each table's knots: an associated constant of the model type, read by the generated code
    // through `mbody::core::table`; a table read from a file makes cargo track that file.
    let table_consts: Vec<syn::Ident> = (0..m.tables.len())
        .map(|k| format_ident!("TABLE_{}", k))
        .collect();
    let table_paths: Vec<TokenStream> = table_consts.iter().map(|c| quote! { #ty::#c }).collect();
    let table_items: Vec<TokenStream> = m
        .tables
        .iter()
        .zip(&table_consts)
        .zip(m.graph.tables())
        .map(|((t, c), knots)| {
            let what = if t.doc.is_empty() {
                String::new()
            } else {
                format!(", {}", t.doc)
            };
            let doc = format!(
                " The knots `[x, T, T', ∫T]` of table `{}`{what} ({} points, SI units).",
                t.name,
                knots.len()
            );
            let rows = knots.iter().map(|k| {
                let v = k.iter().map(|&x| float(x));
                quote! { [#(#v),*] }
            });
            quote! { #[doc = #doc] pub const #c: &'static [[f64; 4]] = &[#(#rows),*]; }
        })
        .collect();
    let table_impl = (!table_items.is_empty()).then(|| {
        quote! {
            #[allow(clippy::all, clippy::pedantic)]
            impl #ty {
                #(#table_items)*
            }
        }
    });
    let table_track = m.tables.iter().filter_map(|t| t.file.as_ref()).map(|f| {
        let f = s(f);
        quote! { const _: &[u8] = include_bytes!(#f); }
    });
    let leaves = Leaves {
        params: &fields,
        coords: n,
        inputs: ni,
        equations: r,
        tables: &table_paths,
    };
    let mut counts = Vec::new();
    let (mut methods, mut derivatives) = (Vec::new(), Vec::new());
    for f in Function::ALL {
        let e = emit(&m.graph, f.outputs(eq), &leaves);
        counts.push(e.operations);
        let body = method(&sig, &e, f, &params_ty);
        if f.is_derivative() {
            derivatives.push(body);
        } else {
            methods.push(body);
        }
    }

    methods.push(table_methods(m, &sig, &leaves, &params_ty));
    let info = model_info(&Info::new(m, source.name, |f| counts[f as usize]));

    let defaults = m.params.iter().zip(&fields).map(|(p, f)| {
        let v = float(p.default);
        quote! { #f: #v }
    });
    let field_docs = m.params.iter().zip(&fields).map(|(p, f)| {
        let doc = format!(" {} [{}]", p.doc, p.unit);
        quote! { #[doc = #doc] pub #f: f64 }
    });
    let values = &fields;
    let names: Vec<Literal> = m.params.iter().map(|p| s(&p.name)).collect();
    let get_arms = names
        .iter()
        .zip(&fields)
        .map(|(n, f)| quote! { #n => Ok(self.#f) });
    let set_arms = names
        .iter()
        .zip(&fields)
        .map(|(n, f)| quote! { #n => self.#f = value });
    let track = source.path.map(|p| {
        let p = s(p);
        quote! { const _: &str = include_str!(#p); }
    });
    let type_doc = format!(
        " {}: {} (compiled from `{}`). {} coordinates, {} inputs, {} parameters.",
        m.name,
        m.description,
        source.name,
        n,
        ni,
        m.params.len()
    );
    let params_doc = format!(
        " Parameters of [`{}`], SI units; `Default` holds the model file's values.",
        m.name
    );

    quote! {
        #[doc = #type_doc]
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct #ty;

        #[doc = #params_doc]
        #[derive(Debug, Clone, PartialEq)]
        pub struct #params_ty {
            #(#field_docs,)*
        }

        impl ::core::default::Default for #params_ty {
            fn default() -> Self {
                Self { #(#defaults,)* }
            }
        }

        impl ::mbody::core::Parameters for #params_ty {
            fn values(&self) -> ::std::vec::Vec<f64> {
                ::std::vec![#(self.#values),*]
            }

            fn get(&self, name: &str) -> ::core::result::Result<f64, ::mbody::core::ParamError> {
                match name {
                    #(#get_arms,)*
                    _ => Err(::mbody::core::ParamError::Unknown {
                        name: name.to_string(),
                        valid: ::std::vec![#(::std::string::String::from(#names)),*],
                    }),
                }
            }

            // With no parameters every name is unknown and the lines after the first match
            // are unreachable.
            #[allow(unreachable_code)]
            fn set(&mut self, name: &str, value: f64) -> ::core::result::Result<(), ::mbody::core::ParamError> {
                #[allow(unreachable_patterns)]
                let known: &'static str = match name {
                    #(#names => #names,)*
                    _ => return Err(::mbody::core::ParamError::Unknown {
                        name: name.to_string(),
                        valid: ::std::vec![#(::std::string::String::from(#names)),*],
                    }),
                };
                if !value.is_finite() {
                    return Err(::mbody::core::ParamError::NotFinite { name: ::std::string::String::from(known), value });
                }
                match name {
                    #(#set_arms,)*
                    _ => {}
                }
                Ok(())
            }
        }

        #track
        #(#table_track)*
        #table_impl

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables, non_snake_case)]
        impl ::mbody::core::Model for #ty {
            type Params = #params_ty;
            type Scratch = ();

            /// Names, units, structure and drawing hints, built on first use.
            fn info(&self) -> &::mbody::core::ModelInfo {
                static INFO: ::std::sync::LazyLock<::mbody::core::ModelInfo> =
                    ::std::sync::LazyLock::new(|| #info);
                &INFO
            }

            fn params(&self) -> #params_ty {
                <#params_ty as ::core::default::Default>::default()
            }

            fn scratch(&self) {}

            #(#methods)*
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables, non_snake_case)]
        impl ::mbody::core::derivatives::ParameterDerivatives for #ty {
            #(#derivatives)*
        }
    }
}
