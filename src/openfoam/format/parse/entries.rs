//! The dictionary tree: entries, sub-dictionaries, skipped `#` directives, an entry's
//! value tokens, and the `FoamFile` header.

use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::parse::lists::ListElem;
use crate::openfoam::format::parse::MAX_DEPTH;
use crate::openfoam::format::parse::{
    Arch, DictEntry, EntryValue, FoamDict, Format, Header, Parser, Token, TokenKind,
};

impl<'a> Parser<'a> {
    // ---- entries ---------------------------------------------------------------------

    fn enter(&mut self, offset: usize) -> Result<(), FoamError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.syntax(offset, "dictionaries nested too deep"));
        }
        Ok(())
    }

    /// Entries up to the end of input (`top`) or the closing `}` (consumed).
    pub(super) fn parse_entries(&mut self, top: bool) -> Result<FoamDict, FoamError> {
        let mut dict = FoamDict::default();
        let open = self.pos;
        loop {
            self.skip_ws()?;
            match self.peek() {
                None if top => break,
                None => {
                    return Err(self.truncated(
                        self.pos,
                        format!(
                            "dictionary opened at {} has no closing '}}'",
                            self.loc_at(open.saturating_sub(1))
                        ),
                    ))
                }
                Some(b'}') if top => return Err(self.syntax(self.pos, "unexpected '}'")),
                Some(b'}') => {
                    self.pos += 1;
                    break;
                }
                Some(b';') => self.pos += 1,
                Some(c) if top && (c.is_ascii_digit() || c == b'(') => {
                    // Keyword-less content (e.g. the patch list of a boundary file).
                    let loc = self.loc_at(self.pos);
                    self.stack.push(String::new());
                    let tokens = self.parse_value_tokens(true)?;
                    self.stack.pop();
                    dict.entries.push(DictEntry {
                        key: String::new(),
                        loc,
                        value: EntryValue::Tokens(tokens),
                    });
                }
                Some(_) => {
                    if let Some(e) = self.parse_entry()? {
                        dict.entries.push(e);
                    }
                }
            }
        }
        Ok(dict)
    }

    /// One entry, whitespace already skipped. `None` for a skipped `#` directive.
    pub(super) fn parse_entry(&mut self) -> Result<Option<DictEntry>, FoamError> {
        let start = self.pos;
        let loc = self.loc_at(start);
        let key = match self.lex_token()? {
            Some(Token {
                kind: TokenKind::Word(w),
                ..
            }) => w,
            Some(Token {
                kind: TokenKind::Str(s),
                ..
            }) => s,
            Some(_) => {
                return Err(self.syntax(
                    start,
                    format!("expected a keyword, found {}", self.found_at(start)),
                ))
            }
            None => return Err(self.truncated(start, "expected a keyword")),
        };
        if key.starts_with('#') {
            self.skip_directive(&key)?;
            return Ok(None);
        }
        self.stack.push(key.clone());
        self.skip_ws()?;
        let value = if self.peek() == Some(b'{') {
            let open = self.pos;
            self.pos += 1;
            self.enter(open)?;
            let d = self.parse_entries(false)?;
            self.depth -= 1;
            EntryValue::Dict(d)
        } else {
            EntryValue::Tokens(self.parse_value_tokens(false)?)
        };
        self.stack.pop();
        Ok(Some(DictEntry { key, loc, value }))
    }

    /// Skips a `#include "file"`-like directive: its one argument (a dictionary for
    /// `#codeStream`-like directives).
    fn skip_directive(&mut self, key: &str) -> Result<(), FoamError> {
        self.stack.push(key.to_string());
        self.skip_ws()?;
        if self.peek() == Some(b'{') {
            let open = self.pos;
            self.pos += 1;
            self.enter(open)?;
            self.parse_entries(false)?;
            self.depth -= 1;
        } else if !matches!(self.peek(), Some(b'}') | None) {
            self.lex_token()?;
        }
        self.stack.pop();
        Ok(())
    }

    /// Tokens up to `;` at bracket depth 0 (consumed), or to the end of input.
    fn parse_value_tokens(&mut self, until_eof: bool) -> Result<Vec<Token>, FoamError> {
        let mut tokens: Vec<Token> = Vec::new();
        // Open brackets: b'(' , b'[' or b'{' (a compact `N{...}` list).
        let mut open: Vec<u8> = Vec::new();
        loop {
            self.skip_ws()?;
            let start = self.pos;
            let Some(c) = self.peek() else {
                if until_eof && open.is_empty() {
                    return Ok(tokens);
                }
                return Err(self.truncated(
                    start,
                    if open.is_empty() {
                        "missing ';'".to_string()
                    } else {
                        format!(
                            "missing closing bracket for '{}'",
                            open[open.len() - 1] as char
                        )
                    },
                ));
            };
            let loc = self.loc_at(start);
            match c {
                b';' if open.is_empty() => {
                    self.pos += 1;
                    if until_eof {
                        continue;
                    }
                    return Ok(tokens);
                }
                b'(' | b'[' => {
                    self.pos += 1;
                    open.push(c);
                    tokens.push(Token {
                        kind: TokenKind::Punct(c as char),
                        loc,
                    });
                }
                b'{' if matches!(tokens.last().map(|t| &t.kind), Some(TokenKind::Int(_))) => {
                    self.pos += 1;
                    open.push(c);
                    tokens.push(Token {
                        kind: TokenKind::Punct('{'),
                        loc,
                    });
                }
                b'{' => {
                    self.pos += 1;
                    self.enter(start)?;
                    let d = self.parse_entries(false)?;
                    self.depth -= 1;
                    tokens.push(Token {
                        kind: TokenKind::Dict(d),
                        loc,
                    });
                }
                b')' | b']' | b'}' => {
                    let want = match c {
                        b')' => b'(',
                        b']' => b'[',
                        _ => b'{',
                    };
                    if open.last() != Some(&want) {
                        return Err(self.syntax(
                            start,
                            if c == b'}' && open.is_empty() {
                                "unexpected '}' (missing ';'?)".to_string()
                            } else {
                                format!("unbalanced '{}'", c as char)
                            },
                        ));
                    }
                    open.pop();
                    self.pos += 1;
                    tokens.push(Token {
                        kind: TokenKind::Punct(c as char),
                        loc,
                    });
                }
                _ => {
                    let Some(tok) = self.lex_token()? else {
                        continue;
                    };
                    match &tok.kind {
                        TokenKind::Word(w) if w == "uniform" => {
                            if let Some(v) = self.try_uniform()? {
                                tokens.push(Token {
                                    kind: TokenKind::Uniform(v),
                                    loc,
                                });
                                continue;
                            }
                            tokens.push(tok);
                        }
                        TokenKind::Word(w) if w.starts_with("List<") => {
                            match ListElem::from_list_word(w) {
                                Some(elem) => {
                                    tokens.push(tok);
                                    let l = self.typed_list(Some(elem))?;
                                    tokens.push(Token { kind: l, loc });
                                }
                                None if self.binary => {
                                    return Err(self.unsupported(
                                        start,
                                        format!("list type '{w}' in a binary file"),
                                    ))
                                }
                                None => tokens.push(tok),
                            }
                        }
                        _ => tokens.push(tok),
                    }
                }
            }
        }
    }

    // ---- header ----------------------------------------------------------------------

    pub(super) fn interpret_header(
        &self,
        entry: &DictEntry,
        start: usize,
    ) -> Result<Header, FoamError> {
        let EntryValue::Dict(d) = &entry.value else {
            return Err(self.syntax(start, "FoamFile must be a dictionary"));
        };
        let at = |key: &str| d.get(key).map(|e| e.loc.offset).unwrap_or(start);
        let unsupported = |key: &str, what: String| FoamError::Unsupported {
            path: self.path_buf(),
            loc: self.loc_at(at(key)),
            entry: format!("FoamFile/{key}"),
            what,
        };
        let format = match d.get_word("format") {
            None | Some("ascii") => Format::Ascii,
            Some("binary") => Format::Binary,
            Some(other) => return Err(unsupported("format", format!("format '{other}'"))),
        };
        let mut arch = Arch::default();
        if let Some(a) = d.get_word("arch") {
            for part in a.split(';').map(str::trim).filter(|s| !s.is_empty()) {
                match part.split_once('=') {
                    None if part == "LSB" => {}
                    None if part == "MSB" => {
                        if format == Format::Binary {
                            return Err(unsupported("arch", "big-endian (MSB) binary".into()));
                        }
                    }
                    Some(("label", v)) => {
                        arch.label_bytes = match v {
                            "32" => 4,
                            "64" => 8,
                            _ => return Err(unsupported("arch", format!("label size {v}"))),
                        }
                    }
                    Some(("scalar", v)) => {
                        arch.scalar_bytes = match v {
                            "32" => 4,
                            "64" => 8,
                            _ => return Err(unsupported("arch", format!("scalar size {v}"))),
                        }
                    }
                    _ => return Err(unsupported("arch", format!("arch '{a}'"))),
                }
            }
        }
        Ok(Header {
            version: d.get_f64("version"),
            format,
            class: d.get_word("class").map(str::to_string),
            object: d.get_word("object").map(str::to_string),
            location: d.get_word("location").map(str::to_string),
            note: d.get_word("note").map(str::to_string),
            arch,
            loc: self.loc_at(at("class")),
        })
    }
}
