//! Typed lists (`List<T> N (...)`, compact `N{value}`, binary `N(raw)`, a labelList
//! file's body) and `uniform` values, parsed eagerly into numeric tokens.

use nom::bytes::complete::take_while1;
use nom::number::complete::{le_f32, le_f64, le_i32, le_i64};

use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::parse::lexer::is_number_start;
use crate::openfoam::format::parse::{NomErr, Parser, TokenKind, MAX_COMPACT_VALUES};
use crate::openfoam::format::value::{FieldValues, ValueKind};

/// What a typed list holds.
#[derive(Debug, Clone, Copy)]
pub(super) enum ListElem {
    Values(ValueKind),
    Label,
}

impl ListElem {
    pub(super) fn from_list_word(w: &str) -> Option<Self> {
        let inner = w.strip_prefix("List<")?.strip_suffix('>')?;
        if inner == "label" {
            return Some(ListElem::Label);
        }
        ValueKind::from_type_name(inner).map(ListElem::Values)
    }

    fn n_components(self) -> usize {
        match self {
            ListElem::Values(k) => k.n_components(),
            ListElem::Label => 1,
        }
    }

    fn name(self) -> &'static str {
        match self {
            ListElem::Values(k) => k.type_name(),
            ListElem::Label => "label",
        }
    }
}

impl<'a> Parser<'a> {
    /// After `uniform`: a number or `(numbers)`. `None` (nothing consumed) for anything
    /// else, e.g. `uniform $internalField`.
    pub(super) fn try_uniform(&mut self) -> Result<Option<Vec<f64>>, FoamError> {
        self.skip_ws()?;
        match self.peek() {
            Some(b'(') => {
                self.pos += 1;
                let mut v = Vec::new();
                loop {
                    self.skip_ws()?;
                    match self.peek() {
                        Some(b')') => {
                            self.pos += 1;
                            return Ok(Some(v));
                        }
                        None => return Err(self.truncated(self.pos, "uniform value ends early")),
                        _ => v.push(self.number()?),
                    }
                }
            }
            Some(c) if is_number_start(c) || c.is_ascii_alphabetic() && self.at_nan_inf() => {
                Ok(Some(vec![self.number()?]))
            }
            _ => Ok(None),
        }
    }

    fn at_nan_inf(&self) -> bool {
        let r = self.rest();
        let n = r.iter().take_while(|c| c.is_ascii_alphabetic()).count();
        matches!(
            r[..n].to_ascii_lowercase().as_slice(),
            b"nan" | b"inf" | b"infinity"
        )
    }

    /// A typed list after its `List<T>` word (`elem`), or the body of a labelList file
    /// (`elem == None`): `N (...)`, `N{value}`, `(...)`, or binary `N(raw)`.
    pub(super) fn typed_list(&mut self, elem: Option<ListElem>) -> Result<TokenKind, FoamError> {
        let elem = elem.unwrap_or(ListElem::Label);
        let ncomp = elem.n_components();
        self.skip_ws()?;
        let start = self.pos;
        let declared = match self.peek() {
            Some(c) if c.is_ascii_digit() => {
                let (rest, digits) =
                    take_while1::<_, _, NomErr<'_>>(|c: u8| c.is_ascii_digit())(self.rest())
                        .map_err(|_| self.syntax(start, "expected a list size"))?;
                let n = std::str::from_utf8(digits)
                    .ok()
                    .and_then(|s| s.parse::<usize>().ok())
                    .ok_or_else(|| self.bad_number(start, digits))?;
                self.advance_to(rest);
                Some(n)
            }
            _ => None,
        };
        self.skip_ws()?;
        let open = self.pos;
        match (self.peek(), declared) {
            (Some(b'('), Some(n)) if self.binary => self.binary_list(elem, n),
            (Some(b'('), _) => {
                self.pos += 1;
                self.ascii_list(elem, declared, open)
            }
            (Some(b'{'), Some(n)) => {
                self.pos += 1;
                let one = self.element(elem, 0)?;
                self.skip_ws()?;
                if self.peek() != Some(b'}') {
                    return Err(if self.pos >= self.src.len() {
                        self.truncated(self.pos, "compact list: missing '}'")
                    } else {
                        self.syntax(
                            self.pos,
                            format!(
                                "compact list: expected '}}', found {}",
                                self.found_at(self.pos)
                            ),
                        )
                    });
                }
                self.pos += 1;
                // Checked before anything is allocated for it.
                let (cap, what) = self.compact_cap;
                if n > cap || n.saturating_mul(ncomp) > MAX_COMPACT_VALUES {
                    return Err(FoamError::Invalid {
                        path: self.path_buf(),
                        loc: self.loc_at(start),
                        entry: self.entry_name(),
                        msg: format!(
                            "compact list {n}{{...}} has more elements than {what} ({})",
                            cap.min(MAX_COMPACT_VALUES / ncomp)
                        ),
                    });
                }
                Ok(match elem {
                    ListElem::Label => TokenKind::Labels(vec![one[0] as i64; n]),
                    ListElem::Values(kind) => TokenKind::List {
                        kind,
                        values: FieldValues::NonUniform {
                            n_components: ncomp,
                            data: one.repeat(n),
                        },
                    },
                })
            }
            (None, _) => Err(self.truncated(self.pos, "list ends early")),
            (Some(_), Some(0)) if self.binary => Ok(finish(elem, Vec::new(), Vec::new())),
            (Some(_), _) => Err(self.syntax(
                self.pos,
                format!(
                    "expected '(' or '{{' to start a List<{}>, found {}",
                    elem.name(),
                    self.found_at(self.pos)
                ),
            )),
        }
    }

    /// One list element: a number (or label), or `(c1 ... cn)`.
    fn element(&mut self, elem: ListElem, index: usize) -> Result<Vec<f64>, FoamError> {
        let ncomp = elem.n_components();
        if ncomp == 1 {
            return Ok(vec![match elem {
                ListElem::Label => self.label()? as f64,
                ListElem::Values(_) => self.number()?,
            }]);
        }
        self.skip_ws()?;
        let start = self.pos;
        match self.peek() {
            Some(b'(') => self.pos += 1,
            None => return Err(self.truncated(start, "list ends early")),
            Some(_) => {
                return Err(self.syntax(
                    start,
                    format!(
                        "expected '(' to start element {index} ({}), found {}",
                        elem.name(),
                        self.found_at(start)
                    ),
                ))
            }
        }
        let mut v = Vec::with_capacity(ncomp);
        loop {
            self.skip_ws()?;
            match self.peek() {
                Some(b')') => {
                    self.pos += 1;
                    break;
                }
                None => return Err(self.truncated(self.pos, "list element ends early")),
                _ => v.push(self.number()?),
            }
        }
        if v.len() != ncomp {
            return Err(self.mismatch(
                start,
                format!("components of element {index} ({})", elem.name()),
                ncomp,
                v.len(),
            ));
        }
        Ok(v)
    }

    fn ascii_list(
        &mut self,
        elem: ListElem,
        declared: Option<usize>,
        open: usize,
    ) -> Result<TokenKind, FoamError> {
        let ncomp = elem.n_components();
        let cap = declared
            .unwrap_or(0)
            .saturating_mul(ncomp)
            .min(self.src.len() - self.pos);
        let mut data: Vec<f64> = Vec::with_capacity(cap);
        let mut labels: Vec<i64> = Vec::new();
        let mut count = 0usize;
        loop {
            self.skip_ws()?;
            match self.peek() {
                Some(b')') => {
                    self.pos += 1;
                    break;
                }
                None => {
                    let msg = match declared {
                        Some(n) => format!("list ends after {count} of {n} elements"),
                        None => format!("list ends after {count} elements"),
                    };
                    return Err(self.truncated(self.pos, msg));
                }
                _ => {
                    if let ListElem::Label = elem {
                        labels.push(self.label()?);
                    } else {
                        data.extend(self.element(elem, count)?);
                    }
                    count += 1;
                }
            }
        }
        if let Some(n) = declared {
            if n != count {
                return Err(self.mismatch(
                    open,
                    format!("elements of List<{}>", elem.name()),
                    n,
                    count,
                ));
            }
        }
        Ok(finish(elem, data, labels))
    }

    /// `(` raw bytes `)` of `n` elements, the position at the `(`.
    fn binary_list(&mut self, elem: ListElem, n: usize) -> Result<TokenKind, FoamError> {
        let open = self.pos;
        let data_start = open + 1;
        let width = match elem {
            ListElem::Label => self.arch.label_bytes,
            ListElem::Values(_) => self.arch.scalar_bytes,
        };
        let ncomp = elem.n_components();
        let avail = self.src.len() - data_start;
        let need = n
            .checked_mul(ncomp)
            .and_then(|v| v.checked_mul(width))
            .filter(|&b| b < avail)
            .ok_or_else(|| {
                self.truncated(
                    open,
                    format!(
                        "binary List<{}> of {n} elements needs {} bytes, {avail} left",
                        elem.name(),
                        n.saturating_mul(ncomp)
                            .saturating_mul(width)
                            .saturating_add(1)
                    ),
                )
            })?;
        if self.first_raw.is_none() {
            self.first_raw = Some(data_start);
        }
        let raw = &self.src[data_start..data_start + need];
        let count = n * ncomp;
        let result = match (elem, width) {
            (ListElem::Label, 4) => nom::multi::count(le_i32::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, Vec::new(), v.into_iter().map(i64::from).collect())),
            (ListElem::Label, _) => nom::multi::count(le_i64::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, Vec::new(), v)),
            (_, 4) => nom::multi::count(le_f32::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, v.into_iter().map(f64::from).collect(), Vec::new())),
            _ => nom::multi::count(le_f64::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, v, Vec::new())),
        };
        let tok = result.map_err(|_| self.truncated(data_start, "binary list ends early"))?;
        let close = data_start + need;
        if self.src.get(close) != Some(&b')') {
            return Err(self.syntax(
                close,
                format!(
                    "binary List<{}>: no ')' after {n} elements ({need} bytes): wrong size or arch?",
                    elem.name()
                ),
            ));
        }
        self.pos = close + 1;
        Ok(tok)
    }
}

fn finish(elem: ListElem, data: Vec<f64>, labels: Vec<i64>) -> TokenKind {
    match elem {
        ListElem::Label => TokenKind::Labels(labels),
        ListElem::Values(kind) => TokenKind::List {
            kind,
            values: FieldValues::NonUniform {
                n_components: kind.n_components(),
                data,
            },
        },
    }
}
