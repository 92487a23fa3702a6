//! The Rust items of a compiled model: the model type, its parameter struct, its metadata and the
//! implementation of `mbody::core::Model` with one generated method per function of the table in
//! `functions.rs`.

use crate::emit::{Emitted, Leaves, emit, float, var};
use crate::equations::Equations;
use crate::functions::{Arg, Function};
use crate::graph::Node;
use crate::lower::{ConstraintKind, Drawing, Model, Symbol, TermKind};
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

fn si_unit(sym: &Symbol) -> String {
    if sym.dim == crate::units::Dim::NONE {
        "1".into()
    } else {
        let t = sym.dim.to_string();
        // `J (N m)` is J.
        t.split(" (").next().unwrap_or_default().to_string()
    }
}

fn symbols(list: &[Symbol]) -> TokenStream {
    let items = list.iter().map(|p| {
        let (name, unit, doc) = (s(&p.name), s(&p.unit), s(&p.doc));
        let si = s(&si_unit(p));
        let d = float(p.default);
        quote! {
            ::mbody::core::Symbol { name: #name, unit: #unit, si_unit: #si, doc: #doc, default: #d }
        }
    });
    quote! { &[#(#items),*] }
}

/// The argument list of a generated function, and the statements that bind its leaves.
struct Signature {
    n: usize,
    m: usize,
}

impl Signature {
    /// `let &[q_0, _, q_2] = q else { return Err(..) };` for the elements the code reads.
    fn bind(&self, name: &str, used: &[bool], len: usize) -> TokenStream {
        let arg = format_ident!("{}", name);
        let pats = (0..len).map(|k| {
            if used.get(k).copied().unwrap_or(false) {
                var(name, k as u16)
            } else {
                quote! { _ }
            }
        });
        let lit = Literal::usize_unsuffixed(len);
        quote! {
            let &[#(#pats),*] = #arg else {
                return Err(::mbody::core::SizeError { argument: #name, expected: #lit, found: #arg.len() });
            };
        }
    }

    fn bind_all(&self, e: &Emitted, args: &[Arg]) -> TokenStream {
        let mut t = TokenStream::new();
        for &a in args {
            let (used, len) = match a {
                Arg::T => continue,
                Arg::Q => (&e.uses.q, self.n),
                Arg::Qd => (&e.uses.qd, self.n),
                Arg::U => (&e.uses.u, self.m),
                Arg::Ud => (&e.uses.ud, self.m),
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

/// The `Model` method of one function: its signature from the table, its body from the graph.
fn method(sig: &Signature, e: &Emitted, f: Function, params_ty: &syn::Ident) -> TokenStream {
    let name = format_ident!("{}", f.name());
    let args = f.args().iter().map(|a| {
        let ident = format_ident!("{}", a.name());
        match a {
            Arg::T => quote! { #ident: f64 },
            _ => quote! { #ident: &[f64] },
        }
    });
    if f.is_scalar() {
        let body = scalar_fn(sig, e, f.args());
        quote! {
            fn #name(&self, p: &#params_ty, #(#args),*) -> ::core::result::Result<f64, ::mbody::core::SizeError> {
                #body
            }
        }
    } else {
        let body = array_fn(sig, e, f.args());
        quote! {
            fn #name(&self, p: &#params_ty, #(#args,)* out: &mut [f64]) -> ::core::result::Result<(), ::mbody::core::SizeError> {
                #body
            }
        }
    }
}

/// All items of a compiled model.
pub fn generate(m: &Model, eq: &Equations, source: &Source) -> TokenStream {
    let n = m.coords.len();
    let ni = m.inputs.len();
    let sig = Signature { n, m: ni };
    let ty = format_ident!("{}", m.name);
    let params_ty = format_ident!("{}Params", m.name);
    let fields: Vec<syn::Ident> = m
        .params
        .iter()
        .map(|p| format_ident!("{}", p.name))
        .collect();
    let leaves = Leaves {
        params: &fields,
        coords: n,
        inputs: ni,
    };
    let mut counts = Vec::new();
    let methods: Vec<TokenStream> = Function::ALL
        .iter()
        .map(|&f| {
            let e = emit(&m.graph, f.outputs(eq), &leaves);
            counts.push((f.name(), e.operations));
            method(&sig, &e, f, &params_ty)
        })
        .collect();

    // ---- metadata ----
    let name = s(&m.name);
    let description = s(&m.description);
    let source_name = s(source.name);
    let params = symbols(&m.params);
    let coords = symbols(&m.coords);
    let inputs = symbols(&m.inputs);
    let all_points = m.points();
    let point_items = all_points.iter().map(|(pn, b, _)| {
        let (pn, bn) = (s(pn), s(&m.bodies[*b].name));
        quote! { ::mbody::core::PointInfo { name: #pn, body: #bn } }
    });
    let mut point_index = std::collections::HashMap::new();
    for (i, p) in all_points.iter().enumerate() {
        point_index.entry(p.0.as_str()).or_insert(i);
    }
    let body_items = m.bodies.iter().map(|b| {
        let bn = s(&b.name);
        let centre = Literal::usize_unsuffixed(
            point_index.get(b.name.as_str()).copied().unwrap_or_default(),
        );
        let own = b.own_coords.iter().map(|&j| s(&m.coords[j].name));
        let angle = match m.graph.node(b.angle) {
            Node::Coord(j) => {
                let name = s(&m.coords[j as usize].name);
                quote! { Some(#name) }
            }
            _ => quote! { None },
        };
        quote! {
            ::mbody::core::BodyInfo { name: #bn, centre: #centre, own_coordinates: &[#(#own),*], angle_coordinate: #angle }
        }
    });
    let constraint_items = m.bodies.iter().filter(|b| b.constraints > 0).map(|b| {
        let bn = s(&b.name);
        let kind = match b.kind {
            ConstraintKind::Pin => quote! { Pin },
            ConstraintKind::Slider => quote! { Slider },
            ConstraintKind::Rolling => quote! { Rolling },
            ConstraintKind::Free | ConstraintKind::Explicit => quote! { Explicit },
        };
        let count = Literal::usize_unsuffixed(b.constraints);
        let d = s(&b.description);
        quote! {
            ::mbody::core::Constraint { body: #bn, kind: ::mbody::core::ConstraintKind::#kind, count: #count, description: #d }
        }
    });
    let drawing_items = m.drawings.iter().map(|d| match d {
        Drawing::Line(ix) => {
            let ix = ix.iter().map(|&i| Literal::usize_unsuffixed(i));
            quote! { ::mbody::core::Drawing::Line(&[#(#ix),*]) }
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
    let contacts = m.contacts.iter().map(|c| s(c));
    let mut energy = Vec::new();
    for b in &m.bodies {
        energy.push((
            "T",
            b.name.clone(),
            format!(
                "T = ½ ({}) |v_{}|² + ½ ({}) ω_{}²",
                b.mass_text, b.name, b.inertia_text, b.name
            ),
        ));
        if m.gravity.is_some() {
            energy.push((
                "V",
                b.name.clone(),
                format!("V = ({}) ({}) y_{}", b.mass_text, m.gravity_text, b.name),
            ));
        }
    }
    for t in &m.terms {
        let kind = match &t.kind {
            TermKind::Potential(_) | TermKind::Law(_) => "V",
            TermKind::Dissipation(_) => "D",
            TermKind::Generalized(..) => "Q",
        };
        energy.push((kind, t.element.clone(), t.formula.clone()));
    }
    let energy_items = energy.iter().map(|(k, e, f)| {
        let (k, e, f) = (s(k), s(e), s(f));
        quote! { ::mbody::core::EnergyTerm { kind: #k, element: #e, formula: #f } }
    });
    let count_items = counts.iter().map(|(f, c)| {
        let (f, c) = (s(f), Literal::usize_unsuffixed(*c));
        quote! { ::mbody::core::OpCount { function: #f, operations: #c } }
    });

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
                        valid: ::std::vec![#(#names),*],
                    }),
                }
            }

            fn set(&mut self, name: &str, value: f64) -> ::core::result::Result<(), ::mbody::core::ParamError> {
                #[allow(unreachable_patterns)]
                let known: &'static str = match name {
                    #(#names => #names,)*
                    _ => return Err(::mbody::core::ParamError::Unknown {
                        name: name.to_string(),
                        valid: ::std::vec![#(#names),*],
                    }),
                };
                if !value.is_finite() {
                    return Err(::mbody::core::ParamError::NotFinite { name: known, value });
                }
                match name {
                    #(#set_arms,)*
                    _ => {}
                }
                Ok(())
            }
        }

        impl #ty {
            /// Names, units, structure and drawing hints of the model.
            pub const INFO: ::mbody::core::ModelInfo = ::mbody::core::ModelInfo {
                name: #name,
                description: #description,
                source: #source_name,
                params: #params,
                coordinates: #coords,
                inputs: #inputs,
                bodies: &[#(#body_items),*],
                constraints: &[#(#constraint_items),*],
                points: &[#(#point_items),*],
                drawings: &[#(#drawing_items),*],
                contacts: &[#(#contacts),*],
                energy_terms: &[#(#energy_items),*],
                op_counts: &[#(#count_items),*],
            };
        }

        #track

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables, non_snake_case)]
        impl ::mbody::core::Model for #ty {
            type Params = #params_ty;

            fn info(&self) -> &'static ::mbody::core::ModelInfo {
                &Self::INFO
            }

            #(#methods)*
        }
    }
}
