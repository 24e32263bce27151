//! The lexer of [`Parser`]: where an offset is (line numbers), the errors that name it,
//! skipping whitespace and comments, and reading tokens, strings and numbers.

use std::path::PathBuf;

use nom::bytes::complete::{take_until, take_while, take_while1};
use nom::IResult;

use crate::openfoam::format::error::{FoamError, Loc};
use crate::openfoam::format::parse::{NomErr, Parser, Token, TokenKind};

fn is_word_byte(c: u8) -> bool {
    !c.is_ascii_whitespace() && !b"\"';{}[]/".contains(&c)
}

pub(super) fn is_number_start(c: u8) -> bool {
    c.is_ascii_digit() || c == b'-' || c == b'+' || c == b'.'
}

fn ws(i: &[u8]) -> IResult<&[u8], &[u8], NomErr<'_>> {
    take_while(|c: u8| c.is_ascii_whitespace())(i)
}

/// A word: word bytes, with `(`/`)` allowed inside when balanced (`div(phi,U)`).
fn word(i: &[u8]) -> IResult<&[u8], &[u8], NomErr<'_>> {
    let mut depth = 0usize;
    let mut n = 0;
    for &c in i {
        if !is_word_byte(c) {
            break;
        }
        if c == b'(' {
            depth += 1;
        } else if c == b')' {
            if depth == 0 {
                break;
            }
            depth -= 1;
        }
        n += 1;
    }
    if n == 0 {
        return Err(nom::Err::Error(nom::error::Error::new(
            i,
            nom::error::ErrorKind::TakeWhile1,
        )));
    }
    Ok((&i[n..], &i[..n]))
}

/// The characters of a number in a numeric context (also `nan`, `inf`).
fn number_text(i: &[u8]) -> IResult<&[u8], &[u8], NomErr<'_>> {
    take_while1(|c: u8| c.is_ascii_alphanumeric() || c == b'+' || c == b'-' || c == b'.')(i)
}

impl<'a> Parser<'a> {
    // ---- locations and errors -------------------------------------------------------

    pub(super) fn rest(&self) -> &'a [u8] {
        self.src.get(self.pos..).unwrap_or(&[])
    }

    pub(super) fn advance_to(&mut self, rest: &'a [u8]) {
        self.pos = self.src.len() - rest.len();
    }

    pub(super) fn peek(&self) -> Option<u8> {
        self.src.get(self.pos).copied()
    }

    pub(crate) fn loc_at(&self, offset: usize) -> Loc {
        let line_ok = match self.first_raw {
            Some(r) => offset < r,
            None => true,
        };
        let line = line_ok.then(|| {
            let offset = offset.min(self.src.len());
            let (from, line) = match self.line_cache.get() {
                (o, l) if o <= offset => (o, l),
                _ => (0, 1),
            };
            let line = line
                + self.src[from..offset]
                    .iter()
                    .filter(|&&c| c == b'\n')
                    .count();
            self.line_cache.set((offset, line));
            line
        });
        Loc { line, offset }
    }

    pub(super) fn entry_name(&self) -> String {
        let name = self
            .stack
            .iter()
            .filter(|s| !s.is_empty())
            .cloned()
            .collect::<Vec<_>>()
            .join("/");
        if name.is_empty() {
            "(top level)".to_string()
        } else {
            name
        }
    }

    pub(super) fn path_buf(&self) -> PathBuf {
        self.path.to_path_buf()
    }

    pub(super) fn syntax(&self, offset: usize, msg: impl Into<String>) -> FoamError {
        FoamError::Syntax {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            msg: msg.into(),
        }
    }

    pub(super) fn truncated(&self, offset: usize, msg: impl Into<String>) -> FoamError {
        FoamError::Truncated {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            msg: msg.into(),
        }
    }

    pub(super) fn bad_number(&self, offset: usize, text: &[u8]) -> FoamError {
        let text: Vec<u8> = text.iter().copied().take(40).collect();
        FoamError::BadNumber {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            text: String::from_utf8_lossy(&text).into_owned(),
        }
    }

    pub(super) fn unsupported(&self, offset: usize, what: impl Into<String>) -> FoamError {
        FoamError::Unsupported {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            what: what.into(),
        }
    }

    pub(super) fn mismatch(
        &self,
        offset: usize,
        what: String,
        expected: usize,
        found: usize,
    ) -> FoamError {
        FoamError::LengthMismatch {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            what,
            expected,
            found,
        }
    }

    /// A short, printable view of what is at `offset`, for messages.
    pub(super) fn found_at(&self, offset: usize) -> String {
        let bytes: Vec<u8> = self
            .src
            .get(offset..)
            .unwrap_or(&[])
            .iter()
            .copied()
            .take_while(|c| !c.is_ascii_whitespace())
            .take(20)
            .collect();
        if bytes.is_empty() {
            "end of file".to_string()
        } else {
            format!("'{}'", String::from_utf8_lossy(&bytes).escape_debug())
        }
    }

    // ---- lexing ----------------------------------------------------------------------

    /// Skips whitespace, `//` and `/* */` comments.
    pub(super) fn skip_ws(&mut self) -> Result<(), FoamError> {
        loop {
            if let Ok((rest, _)) = ws(self.rest()) {
                self.advance_to(rest);
            }
            let r = self.rest();
            if r.starts_with(b"//") {
                let n = r.iter().position(|&c| c == b'\n').unwrap_or(r.len());
                self.pos += n;
            } else if r.starts_with(b"/*") {
                let start = self.pos;
                match take_until::<_, _, NomErr<'_>>(&b"*/"[..])(&r[2..]) {
                    Ok((rest, _)) => self.advance_to(&rest[2..]),
                    Err(_) => return Err(self.truncated(start, "unterminated /* comment")),
                }
            } else {
                return Ok(());
            }
        }
    }

    pub(super) fn at_keyword(&self, kw: &[u8]) -> bool {
        let r = self.rest();
        r.starts_with(kw) && r.get(kw.len()).is_none_or(|&c| !is_word_byte(c))
    }

    /// Reads one token (after whitespace has been skipped). `None` at the end of input.
    pub(super) fn lex_token(&mut self) -> Result<Option<Token>, FoamError> {
        let start = self.pos;
        let loc = self.loc_at(start);
        let Some(c) = self.peek() else {
            return Ok(None);
        };
        let kind = match c {
            b'(' | b')' | b'[' | b']' | b'{' | b'}' | b';' | b'\'' | b'/' => {
                self.pos += 1;
                TokenKind::Punct(c as char)
            }
            b'"' => TokenKind::Str(self.lex_string()?),
            c if is_number_start(c) => {
                let r = self.rest();
                let n = r
                    .iter()
                    .take_while(|&&c| c.is_ascii_digit() || b"+-.eE".contains(&c))
                    .count();
                let text = &r[..n];
                self.pos += n;
                if n == 1 && !c.is_ascii_digit() {
                    TokenKind::Punct(c as char)
                } else {
                    let s = std::str::from_utf8(text).map_err(|_| self.bad_number(start, text))?;
                    if s.bytes()
                        .all(|b| b.is_ascii_digit() || b == b'-' || b == b'+')
                    {
                        match s.parse::<i64>() {
                            Ok(i) => TokenKind::Int(i),
                            Err(_) => TokenKind::Num(
                                s.parse::<f64>().map_err(|_| self.bad_number(start, text))?,
                            ),
                        }
                    } else {
                        TokenKind::Num(s.parse::<f64>().map_err(|_| self.bad_number(start, text))?)
                    }
                }
            }
            _ => match word(self.rest()) {
                Ok((rest, w)) => {
                    self.advance_to(rest);
                    TokenKind::Word(String::from_utf8_lossy(w).into_owned())
                }
                Err(_) => {
                    // Not reachable for valid bytes; be safe with garbage.
                    self.pos += 1;
                    TokenKind::Punct(c as char)
                }
            },
        };
        Ok(Some(Token { kind, loc }))
    }

    /// A `"..."` string; `\"` is an escaped quote.
    fn lex_string(&mut self) -> Result<String, FoamError> {
        let start = self.pos;
        let r = self.rest();
        let mut out = Vec::new();
        let mut i = 1;
        loop {
            match r.get(i) {
                None => return Err(self.truncated(start, "unterminated string")),
                Some(b'"') => break,
                Some(b'\\') if r.get(i + 1) == Some(&b'"') => {
                    out.push(b'"');
                    i += 2;
                }
                Some(&c) => {
                    out.push(c);
                    i += 1;
                }
            }
        }
        self.pos += i + 1;
        Ok(String::from_utf8_lossy(&out).into_owned())
    }

    /// A number in a numeric context.
    pub(super) fn number(&mut self) -> Result<f64, FoamError> {
        self.skip_ws()?;
        let start = self.pos;
        match number_text(self.rest()) {
            Ok((rest, text)) => {
                let v = std::str::from_utf8(text)
                    .ok()
                    .and_then(|s| s.parse::<f64>().ok())
                    .ok_or_else(|| self.bad_number(start, text))?;
                self.advance_to(rest);
                Ok(v)
            }
            Err(_) if self.pos >= self.src.len() => Err(self.truncated(start, "expected a number")),
            Err(_) => {
                let r = self.rest();
                let n = r
                    .iter()
                    .take_while(|c| !c.is_ascii_whitespace())
                    .count()
                    .max(1);
                Err(self.bad_number(start, &r[..n]))
            }
        }
    }

    /// An integer label in a numeric context.
    pub(super) fn label(&mut self) -> Result<i64, FoamError> {
        self.skip_ws()?;
        let start = self.pos;
        match number_text(self.rest()) {
            Ok((rest, text)) => {
                let v = std::str::from_utf8(text)
                    .ok()
                    .and_then(|s| s.parse::<i64>().ok())
                    .ok_or_else(|| self.bad_number(start, text))?;
                self.advance_to(rest);
                Ok(v)
            }
            Err(_) if self.pos >= self.src.len() => {
                Err(self.truncated(start, "expected an integer"))
            }
            Err(_) => Err(self.bad_number(start, &self.rest()[..1])),
        }
    }
}
