//! Code generation: the filter struct, its `TransferFunction` impl, and for strictly proper
//! filters the ḟ counterpart type and the `ConvolutionFilter` impl.
//!
//! Generated code names only `::observer_core::__private::…` paths, never the user's imports.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use syn::Ident;

use crate::ast::{Declaration, Declarations};
use crate::rational::{Coef, Poly};
use crate::valid::{self, Analysed, Atom};

pub fn expand(decls: &Declarations) -> TokenStream {
    let mut out = TokenStream::new();
    for d in &decls.0 {
        match valid::analyse(d) {
            Ok(a) => match expand_one(d, &a) {
                Ok(t) => out.extend(t),
                Err(e) => {
                    out.extend(e.to_compile_error());
                    out.extend(fallback(d));
                }
            },
            Err(e) => {
                out.extend(e.to_compile_error());
                out.extend(fallback(d));
            }
        }
    }
    out
}

fn scalar(v: f64) -> TokenStream {
    let lit = Literal::f64_suffixed(v);
    quote!(<T as ::observer_core::__private::Scalar>::of_f64(#lit))
}

struct Gen<'a> {
    atoms: &'a [Atom],
    params: &'a [Ident],
}

impl Gen<'_> {
    fn coef(&self, c: &Coef) -> TokenStream {
        if c.is_zero() {
            return scalar(0.0);
        }
        let terms = c.0.iter().map(|(mono, q)| {
            let factors: Vec<TokenStream> = mono
                .iter()
                .flat_map(|&(atom, e)| std::iter::repeat_n(self.atom(atom), e as usize))
                .collect();
            if factors.is_empty() {
                return scalar(q.to_f64());
            }
            let product = insert_stars(&factors);
            if q.is_one() {
                quote!((#product))
            } else {
                let s = scalar(q.to_f64());
                quote!((#s * #product))
            }
        });
        let terms: Vec<TokenStream> = terms.collect();
        quote!((#(#terms)+*))
    }

    fn atom(&self, i: usize) -> TokenStream {
        match &self.atoms[i] {
            Atom::Param(p) => {
                let id = &self.params[*p];
                quote!(#id)
            }
            Atom::Call { func, num, den } => {
                let f = format_ident!("{}", func);
                let n = self.coef(num);
                let d = self.coef(den);
                quote!(<T as ::observer_core::__private::nalgebra::ComplexField>::#f(#n / #d))
            }
            // The exact bits of the compile-time value (a decimal literal could also trip
            // clippy's `approx_constant` in the user's crate, e.g. √2 in a Butterworth).
            Atom::Const(bits) => {
                let lit = Literal::u64_suffixed(*bits);
                quote!(<T as ::observer_core::__private::Scalar>::of_f64(f64::from_bits(#lit)))
            }
            Atom::Value { num, den } => {
                let n = self.coef(num);
                let d = self.coef(den);
                quote!((#n / #d))
            }
        }
    }

    fn render_coef(&self, c: &Coef) -> String {
        if c.is_zero() {
            return "0".into();
        }
        let terms: Vec<String> =
            c.0.iter()
                .map(|(mono, q)| {
                    let mut factors: Vec<String> = Vec::new();
                    for &(atom, e) in mono {
                        let a = self.render_atom(atom);
                        factors.push(if e == 1 { a } else { format!("{a}^{e}") });
                    }
                    if factors.is_empty() {
                        q.to_string()
                    } else if q.is_one() {
                        factors.join("·")
                    } else {
                        format!("{q}·{}", factors.join("·"))
                    }
                })
                .collect();
        if terms.len() == 1 {
            terms[0].clone()
        } else {
            format!("({})", terms.join(" + "))
        }
    }

    fn render_atom(&self, i: usize) -> String {
        match &self.atoms[i] {
            Atom::Param(p) => self.params[*p].to_string(),
            Atom::Call { func, num, den } => {
                let d = self.render_coef(den);
                if d == "1" {
                    format!("{func}({})", self.render_coef(num))
                } else {
                    format!("{func}({} / {d})", self.render_coef(num))
                }
            }
            Atom::Const(bits) => format!("{:.6}", f64::from_bits(*bits)),
            Atom::Value { num, den } => {
                let d = self.render_coef(den);
                if d == "1" {
                    format!("({})", self.render_coef(num))
                } else {
                    format!("({} / {d})", self.render_coef(num))
                }
            }
        }
    }

    fn render_poly(&self, p: &Poly) -> String {
        let mut terms = Vec::new();
        for k in (0..p.0.len()).rev() {
            let c = &p.0[k];
            if c.is_zero() {
                continue;
            }
            let cs = self.render_coef(c);
            let sk = match k {
                0 => String::new(),
                1 => "s".into(),
                _ => format!("s^{k}"),
            };
            terms.push(match (cs.as_str(), sk.is_empty()) {
                (_, true) => cs,
                ("1", false) => sk,
                _ => format!("{cs}·{sk}"),
            });
        }
        if terms.is_empty() {
            "0".into()
        } else {
            terms.join(" + ")
        }
    }
}

fn insert_stars(factors: &[TokenStream]) -> TokenStream {
    let mut it = factors.iter();
    let first = it.next().cloned().unwrap_or_default();
    it.fold(first, |acc, f| quote!(#acc * #f))
}

fn struct_def(
    d: &Declaration,
    name: &Ident,
    docs: &[String],
    attrs: &[&syn::Attribute],
) -> TokenStream {
    let vis = &d.vis;
    let params = &d.params;
    let param_docs = params
        .iter()
        .map(|p| format!("The parameter `{p}` of F(s)."));
    let marker = if params.is_empty() {
        quote!(#[doc(hidden)] pub __scalar: ::observer_core::__private::core::marker::PhantomData<T>,)
    } else {
        quote!()
    };
    let marker_init = if params.is_empty() {
        quote!(__scalar: ::observer_core::__private::core::marker::PhantomData,)
    } else {
        quote!()
    };
    let names: Vec<String> = params.iter().map(|p| p.to_string()).collect();
    quote! {
        #(#attrs)*
        #(#[doc = #docs])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #vis struct #name<T = f64> {
            #( #[doc = #param_docs] pub #params: T, )*
            #marker
        }

        impl<T: ::observer_core::__private::Scalar> #name<T> {
            /// The parameter names, in declaration order.
            pub const PARAMETERS: &'static [&'static str] = &[#(#names),*];

            /// A filter with these parameter values.
            #[allow(clippy::too_many_arguments)]
            pub const fn new(#(#params: T),*) -> Self {
                Self { #(#params,)* #marker_init }
            }
        }
    }
}

fn expand_one(d: &Declaration, a: &Analysed) -> syn::Result<TokenStream> {
    let g = Gen {
        atoms: &a.atoms,
        params: &d.params,
    };
    let overflow = |_| {
        valid::spanned_error(
            d.body.start,
            d.body.end,
            "coefficient arithmetic overflowed",
        )
    };
    let n = a.order;
    let n_lit = Literal::usize_unsuffixed(n);
    let name = &d.name;
    let params = &d.params;
    let lead_c = a.den.coef(n);
    let lead = g.coef(&lead_c);
    let unpack = quote!(let Self { #(#params,)* .. } = *self;);
    let den: Vec<TokenStream> = (0..n).map(|i| g.coef(&a.den.coef(n - 1 - i))).collect();
    let user_attrs: Vec<&syn::Attribute> = d
        .attrs
        .iter()
        .filter(|at| !at.path().is_ident("biproper"))
        .collect();

    // F and its ḟ counterpart share the denominator.
    let denominator_fn = quote! {
        #[allow(unused_variables)]
        #[inline]
        fn denominator(&self) -> [T; #n_lit] {
            #unpack
            let __lead = #lead;
            [#( #den / __lead ),*]
        }
    };
    let rendered = format!(
        "F(s) = ({}) / ({})",
        g.render_poly(&a.num),
        g.render_poly(&a.den)
    );
    let (numerator_body, feedthrough_fn) = if a.biproper {
        let num_n = a.num.coef(n);
        // F = D + R/den with D = num_n/lead and R = (num·lead − den·num_n)/lead.
        let rem = a
            .num
            .scale(&lead_c)
            .and_then(|p| a.den.scale(&num_n).map(|q| (p, q)))
            .and_then(|(p, q)| p.add(&q.neg()))
            .map_err(overflow)?;
        let coeffs: Vec<TokenStream> = (0..n).map(|i| g.coef(&rem.coef(n - 1 - i))).collect();
        let dn = g.coef(&num_n);
        (
            quote!(#unpack let __lead = #lead; [#( #coeffs / (__lead * __lead) ),*]),
            quote! {
                #[allow(unused_variables)]
                #[inline]
                fn feedthrough(&self) -> T { #unpack #dn / #lead }
            },
        )
    } else {
        let coeffs: Vec<TokenStream> = (0..n).map(|i| g.coef(&a.num.coef(n - 1 - i))).collect();
        (
            quote!(#unpack let __lead = #lead; [#( #coeffs / __lead ),*]),
            quote!(),
        )
    };

    let kind = if a.biproper {
        "biproper (a section for series compositions; no ḟ counterpart)"
    } else {
        "strictly proper"
    };
    let docs = vec![
        String::new(),
        format!("Generated by `transfer_function!`: {rendered}, order {n}, {kind}."),
        String::new(),
        "Implements `TransferFunction` (coefficients, controller canonical state space, frequency response)".into(),
        if a.biproper {
            String::new()
        } else {
            format!("and `ConvolutionFilter`, whose ḟ counterpart is [`{name}Derivative`].")
        },
    ];
    let mut out = struct_def(d, name, &docs, &user_attrs);
    out.extend(quote! {
        impl<T: ::observer_core::__private::Scalar> ::observer_core::__private::TransferFunction<T, #n_lit> for #name<T> {
            #denominator_fn

            #[allow(unused_variables)]
            #[inline]
            fn numerator(&self) -> [T; #n_lit] {
                #numerator_body
            }

            #feedthrough_fn
        }
    });

    if let Some(dnum) = &a.derivative_num {
        let dname = format_ident!("{}Derivative", name);
        let dcoeffs: Vec<TokenStream> = (0..n).map(|i| g.coef(&dnum.coef(n - 1 - i))).collect();
        let f0 = g.render_coef(&a.num.coef(n - 1));
        let lead_s = g.render_coef(&lead_c);
        let f0_text = if lead_s == "1" {
            f0
        } else {
            format!("{f0} / {lead_s}")
        };
        let drendered = format!(
            "s·F(s) − f(0⁺) = ({}) / ({}), with f(0⁺) = {f0_text}",
            g.render_poly(dnum),
            g.render_poly(&a.den.scale(&lead_c).map_err(overflow)?)
        );
        let ddocs = vec![
            format!("The ḟ counterpart of [`{name}`]: the transfer function of the time derivative of its impulse response (Eq. 10)."),
            String::new(),
            format!("Generated by `transfer_function!`: {drendered}."),
        ];
        out.extend(struct_def(d, &dname, &ddocs, &[]));
        let copy_params =
            quote!(#dname { #(#params: self.#params,)* ..#dname::new(#(self.#params),*) });
        out.extend(quote! {
            impl<T: ::observer_core::__private::Scalar> ::observer_core::__private::TransferFunction<T, #n_lit> for #dname<T> {
                #denominator_fn

                #[allow(unused_variables)]
                #[inline]
                fn numerator(&self) -> [T; #n_lit] {
                    #unpack
                    let __lead = #lead;
                    [#( #dcoeffs / (__lead * __lead) ),*]
                }
            }

            impl<T: ::observer_core::__private::Scalar> ::observer_core::__private::ConvolutionFilter<T, #n_lit> for #name<T> {
                type Derivative = #dname<T>;

                #[inline]
                #[allow(clippy::needless_update)]
                fn derivative(&self) -> #dname<T> {
                    #copy_params
                }
            }
        });
    }
    Ok(out)
}

/// After an error: the struct alone, so that uses of the type elsewhere do not add errors.
fn fallback(d: &Declaration) -> TokenStream {
    let attrs: Vec<&syn::Attribute> = d
        .attrs
        .iter()
        .filter(|a| !a.path().is_ident("biproper"))
        .collect();
    let mut params: Vec<Ident> = Vec::new();
    for p in &d.params {
        if !params.contains(p) {
            params.push(p.clone());
        }
    }
    let deduplicated = Declaration {
        attrs: Vec::new(),
        vis: d.vis.clone(),
        name: d.name.clone(),
        params,
        body: crate::ast::Node {
            kind: crate::ast::Kind::Num(crate::rational::Q::ONE),
            start: d.body.start,
            end: d.body.end,
        },
    };
    struct_def(&deduplicated, &d.name, &[], &attrs)
}
