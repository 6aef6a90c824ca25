//! A built-in 3x5 pixel font (no system fonts): digits, upper- and lower-case ASCII
//! letters, and the punctuation plot labels need. Lower-case letters have a 3-row
//! x-height, ascenders reach the cap height, and a sixth row holds descenders (g j p q y ,).
//! Characters without a glyph are drawn as `?`.

/// Columns per glyph.
pub(crate) const GLYPH_WIDTH: u32 = 3;
/// Rows per glyph, descender row included.
pub(crate) const GLYPH_ROWS: u32 = 6;
/// Horizontal advance per character, in glyph columns (3 + 1 space).
const ADVANCE: u32 = 4;

/// One row per u8 (3 low bits, 4 = left column), top row first.
type Glyph = [u8; 6];

const fn g5(r: [u8; 5]) -> Glyph {
    [r[0], r[1], r[2], r[3], r[4], 0]
}

/// The glyph of `c` (`?` for characters the font lacks).
pub(crate) fn glyph(c: char) -> Glyph {
    lookup(c).unwrap_or(QUESTION)
}

const QUESTION: Glyph = g5([7, 1, 2, 0, 2]);

/// The glyph of `c`, `None` when the font lacks it.
fn lookup(c: char) -> Option<Glyph> {
    Some(match c {
        '0' => g5([7, 5, 5, 5, 7]),
        '1' => g5([2, 6, 2, 2, 7]),
        '2' => g5([7, 1, 7, 4, 7]),
        '3' => g5([7, 1, 7, 1, 7]),
        '4' => g5([5, 5, 7, 1, 1]),
        '5' => g5([7, 4, 7, 1, 7]),
        '6' => g5([7, 4, 7, 5, 7]),
        '7' => g5([7, 1, 1, 1, 1]),
        '8' => g5([7, 5, 7, 5, 7]),
        '9' => g5([7, 5, 7, 1, 7]),
        'A' => g5([2, 5, 7, 5, 5]),
        'B' => g5([6, 5, 6, 5, 6]),
        'C' => g5([3, 4, 4, 4, 3]),
        'D' => g5([6, 5, 5, 5, 6]),
        'E' => g5([7, 4, 6, 4, 7]),
        'F' => g5([7, 4, 6, 4, 4]),
        'G' => g5([3, 4, 5, 5, 3]),
        'H' => g5([5, 5, 7, 5, 5]),
        'I' => g5([7, 2, 2, 2, 7]),
        'J' => g5([1, 1, 1, 5, 2]),
        'K' => g5([5, 5, 6, 5, 5]),
        'L' => g5([4, 4, 4, 4, 7]),
        'M' => g5([5, 7, 7, 5, 5]),
        'N' => g5([6, 5, 5, 5, 5]),
        'O' => g5([2, 5, 5, 5, 2]),
        'P' => g5([6, 5, 6, 4, 4]),
        'Q' => g5([2, 5, 5, 6, 3]),
        'R' => g5([6, 5, 6, 5, 5]),
        'S' => g5([3, 4, 2, 1, 6]),
        'T' => g5([7, 2, 2, 2, 2]),
        'U' => g5([5, 5, 5, 5, 7]),
        'V' => g5([5, 5, 5, 5, 2]),
        'W' => g5([5, 5, 7, 7, 5]),
        'X' => g5([5, 5, 2, 5, 5]),
        'Y' => g5([5, 5, 2, 2, 2]),
        'Z' => g5([7, 1, 2, 4, 7]),
        'a' => [0, 0, 3, 5, 7, 0],
        'b' => [4, 4, 6, 5, 6, 0],
        'c' => [0, 0, 3, 4, 3, 0],
        'd' => [1, 1, 3, 5, 3, 0],
        'e' => [0, 2, 5, 6, 3, 0],
        'f' => [1, 2, 7, 2, 2, 0],
        'g' => [0, 0, 3, 5, 3, 6],
        'h' => [4, 4, 6, 5, 5, 0],
        'i' => [2, 0, 2, 2, 2, 0],
        'j' => [1, 0, 1, 1, 1, 6],
        'k' => [4, 4, 5, 6, 5, 0],
        'l' => [6, 2, 2, 2, 7, 0],
        'm' => [0, 0, 7, 7, 5, 0],
        'n' => [0, 0, 6, 5, 5, 0],
        'o' => [0, 0, 2, 5, 2, 0],
        'p' => [0, 0, 6, 5, 6, 4],
        'q' => [0, 0, 3, 5, 3, 1],
        'r' => [0, 0, 5, 6, 4, 0],
        's' => [0, 3, 4, 1, 6, 0],
        't' => [0, 2, 7, 2, 3, 0],
        'u' => [0, 0, 5, 5, 3, 0],
        'v' => [0, 0, 5, 5, 2, 0],
        'w' => [0, 0, 5, 7, 7, 0],
        'x' => [0, 0, 5, 2, 5, 0],
        'y' => [0, 0, 5, 5, 3, 6],
        'z' => [0, 0, 6, 2, 3, 0],
        ' ' => [0; 6],
        '-' => g5([0, 0, 7, 0, 0]),
        '+' => g5([0, 2, 7, 2, 0]),
        '=' => g5([0, 7, 0, 7, 0]),
        '.' => g5([0, 0, 0, 0, 2]),
        ',' => [0, 0, 0, 0, 2, 4],
        ':' => g5([0, 2, 0, 2, 0]),
        '/' => g5([1, 1, 2, 4, 4]),
        '%' => g5([5, 1, 2, 4, 5]),
        '(' => g5([1, 2, 2, 2, 1]),
        ')' => g5([4, 2, 2, 2, 4]),
        '<' => g5([1, 2, 4, 2, 1]),
        '>' => g5([4, 2, 1, 2, 4]),
        '^' => g5([2, 5, 0, 0, 0]),
        '_' => g5([0, 0, 0, 0, 7]),
        '\'' => g5([2, 2, 0, 0, 0]),
        '*' => g5([0, 5, 2, 5, 0]),
        '|' => g5([2, 2, 2, 2, 2]),
        '±' => g5([2, 7, 2, 0, 7]),
        '?' => QUESTION,
        _ => return None,
    })
}

/// Width in pixels of `s` drawn at `scale` (no trailing space).
pub(crate) fn text_width(s: &str, scale: u32) -> u32 {
    let n = s.chars().count() as u32;
    if n == 0 {
        0
    } else {
        (n * ADVANCE - (ADVANCE - GLYPH_WIDTH)) * scale
    }
}

/// Height in pixels of a line of text at `scale`, descender row included.
pub(crate) fn text_height(scale: u32) -> u32 {
    GLYPH_ROWS * scale
}

/// Calls `dot(dx, dy)` for every lit font pixel of `s` (unscaled glyph units), left to
/// right; `dx` counts columns from the first glyph's left edge, `dy` rows from the top.
pub(crate) fn for_each_dot(s: &str, mut dot: impl FnMut(u32, u32)) {
    for (k, c) in s.chars().enumerate() {
        let g = glyph(c);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..GLYPH_WIDTH {
                if bits & (4 >> col) != 0 {
                    dot(k as u32 * ADVANCE + col, row as u32);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn letters_and_digits_have_distinct_glyphs() {
        let chars: Vec<char> = ('0'..='9').chain('A'..='Z').chain('a'..='z').collect();
        for &c in &chars {
            let g = lookup(c).unwrap_or_else(|| panic!("no glyph for {c}"));
            assert!(g.iter().any(|&r| r != 0), "blank glyph {c}");
            assert!(g.iter().all(|&r| r < 8), "glyph {c} wider than 3");
            if c.is_ascii_digit() || c.is_ascii_uppercase() {
                assert_eq!(g[5], 0, "{c} uses the descender row");
            }
        }
        for (i, &a) in chars.iter().enumerate() {
            for &b in &chars[i + 1..] {
                // 'O' and '0' differ by corners, 'l' and '1' by the foot: all must differ.
                assert_ne!(lookup(a), lookup(b), "{a} and {b} look the same");
            }
        }
        for c in "-/%.:()+=,_±".chars() {
            assert!(lookup(c).is_some(), "no glyph for {c}");
        }
        assert_eq!(glyph('~'), QUESTION);
    }

    #[test]
    fn widths_and_dots() {
        assert_eq!(text_width("", 2), 0);
        assert_eq!(text_width("1", 2), 6);
        assert_eq!(text_width("10", 2), 14);
        assert_eq!(text_height(2), 12);
        let mut dots = vec![];
        for_each_dot("-1", |x, y| dots.push((x, y)));
        // '-' is the middle row of the first cell; '1' starts at column 4.
        assert!(dots.starts_with(&[(0, 2), (1, 2), (2, 2)]));
        assert!(dots.contains(&(5, 0)) && dots.contains(&(4, 1)) && dots.contains(&(6, 4)));
        assert_eq!(dots.len(), 3 + 8);
    }
}
