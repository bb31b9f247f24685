/* granlib's book: its own page behaviour, on every page (html_js_files in _config.yml), beside
 * its own style sheet (granlib.css).
 *
 * 1. The sidebar toggles that a reader sees do what they say.
 *
 * The page has two copies of each sidebar toggle: one in the site header (.bd-header), which
 * sphinx-book-theme hides (`.bd-header button.sidebar-toggle {display: none}`), and the one
 * shown in the article header (.bd-header-article).  Both themes bind their behaviour with
 * `document.querySelector(".primary-toggle")` / `(".secondary-toggle")`, which returns the
 * first copy in the page -- the hidden header one:
 *
 *  - pydata-sphinx-theme 0.17 (setupMobileSidebarKeyboardHandlers) opens the sidebar as a
 *    modal <dialog> (#pst-primary-sidebar-modal, #pst-secondary-sidebar-modal) from it;
 *  - sphinx-book-theme 1.3 (fixSidebarToggle) collapses the primary sidebar on a wide screen
 *    (>= 992 px, class pst-sidebar-hidden) from it, in the capture phase before the dialog.
 *
 * So the visible buttons had no handler at all: at 400 px the hamburger and the "on this page"
 * button left the navigation closed, and at 1280 px the primary toggle did not collapse it.
 *
 * The fix: a click on a visible copy is handed to the copy the themes bound (an element's
 * click() dispatches a click even when it is not displayed), so each width gets the themes'
 * own behaviour -- the dialog on a narrow screen (closed again by Escape or a click outside
 * it, the themes' handlers), the collapsed sidebar on a wide one (a second click brings it
 * back).  The visible buttons also say what they control and whether it is open.
 *
 * 2. A number in a table is never broken across lines.
 *
 * Chromium may break a line after a hyphen-minus followed by a digit, so a narrow column of
 * "+2.62e-04" showed "+2.62e-" over "04" (at 1280 px as at 400 px: the table's automatic
 * layout narrows a column down to its cells' break opportunities).  No CSS property removes
 * that break opportunity (hyphens, line-break, word-break leave it) and CSS cannot select a
 * cell by its text, while `white-space: nowrap` on every cell would put the prose cells of
 * the book's tables on one line.  So each token of a table cell that holds a digit and a sign
 * or dash goes into a span.granlib-number (white-space: nowrap, granlib.css); the table then
 * scrolls inside its own box (granlib.css) when its columns need more than the page's width.
 * Text holding TeX ($, \( ...) and typeset or code elements are left alone.
 *
 * 3. Search results without raw TeX (readableSearchSummaries, below).
 *
 * 4. A figure of several panels stays readable on a phone (wideFiguresScroll, below): scaled
 * to a 400 px column, a 1000 px wide two-panel figure has its tick labels at about 4 px.  On a
 * narrow screen such a figure keeps at least 90 % of its drawn width and scrolls sideways in
 * its own box (the page does not), and a tap opens it at full size.
 */
(function () {
  "use strict";

  const KINDS = [
    {toggle: ".primary-toggle", sidebar: "pst-primary-sidebar", dialog: "pst-primary-sidebar-modal"},
    {toggle: ".secondary-toggle", sidebar: "pst-secondary-sidebar",
     dialog: "pst-secondary-sidebar-modal"},
  ];

  // -- 1. the sidebar toggles ----------------------------------------------------------------

  function setUp() {
    for (const kind of KINDS) {
      const buttons = Array.from(document.querySelectorAll(kind.toggle));
      const bound = buttons[0];   // what the themes' querySelector found
      const sidebar = document.getElementById(kind.sidebar);
      const dialog = document.getElementById(kind.dialog);
      if (!bound || !sidebar) continue;
      const others = buttons.slice(1);

      // open: the dialog is shown, or (wide screen, primary sidebar) it is not collapsed
      const isOpen = () => (dialog && dialog.open)
        || (kind.toggle === ".primary-toggle" && window.matchMedia("(min-width: 992px)").matches
            && !sidebar.classList.contains("pst-sidebar-hidden")
            && !(dialog && dialog.classList.contains("pst-sidebar-hidden")));
      const sayState = () => buttons.forEach(b => b.setAttribute("aria-expanded", String(isOpen())));

      for (const button of others) {
        button.setAttribute("aria-controls", kind.sidebar);
        if (!button.getAttribute("aria-label")) {
          button.setAttribute("aria-label", button.getAttribute("title")
            || (kind.toggle === ".primary-toggle" ? "Site navigation" : "On this page"));
        }
        // capture, and stop here: whatever the themes may bind to this copy one day, the
        // click reaches their behaviour exactly once, through the copy they bound
        button.addEventListener("click", event => {
          event.preventDefault();
          event.stopImmediatePropagation();
          bound.click();
          // a mouse click leaves no tooltip standing over the page (the themes blur their
          // own copy for this); a key press keeps the focus where the reader is
          if (event.detail > 0) button.blur();
          sayState();
        }, true);
      }
      if (dialog) {
        dialog.addEventListener("close", sayState);
      }
      window.addEventListener("resize", sayState);
      sayState();
    }
  }

  // -- 2. numbers in tables kept whole ------------------------------------------------------

  const SKIP = ".math, mjx-container, code, pre, script, style, kbd, .granlib-number";
  const TOKEN = /\S+/g;
  const DIGIT = /\d/;
  // a break opportunity inside the token: after a sign, a dash or a slash (not a leading one)
  const SIGN = /[-+\u2212\u2013\u2014\/]/;

  function keepNumbersWhole() {
    const cells = document.querySelectorAll("article table td, article table th");
    for (const cell of cells) {
      const walker = document.createTreeWalker(cell, NodeFilter.SHOW_TEXT);
      const nodes = [];
      while (walker.nextNode()) nodes.push(walker.currentNode);
      for (const node of nodes) {
        const text = node.nodeValue;
        const parent = node.parentElement;
        if (!parent || parent.closest(SKIP) || /[$\\]/.test(text)) continue;
        const parts = [];
        let last = 0, m;
        TOKEN.lastIndex = 0;
        while ((m = TOKEN.exec(text))) {
          const token = m[0];
          if (!DIGIT.test(token) || !SIGN.test(token.slice(1))) continue;
          if (m.index > last) parts.push(document.createTextNode(text.slice(last, m.index)));
          const span = document.createElement("span");
          span.className = "granlib-number";
          span.textContent = token;
          parts.push(span);
          last = m.index + token.length;
        }
        if (!parts.length) continue;
        if (last < text.length) parts.push(document.createTextNode(text.slice(last)));
        node.replaceWith(...parts);
      }
    }
  }

  // -- 3. search results without raw TeX ----------------------------------------------------

  const GREEK = {alpha: "α", beta: "β", gamma: "γ", delta: "δ", epsilon: "ε", varepsilon: "ε",
    zeta: "ζ", eta: "η", theta: "θ", vartheta: "ϑ", iota: "ι", kappa: "κ", lambda: "λ", mu: "μ",
    nu: "ν", xi: "ξ", pi: "π", rho: "ρ", sigma: "σ", tau: "τ", upsilon: "υ", phi: "φ",
    varphi: "φ", chi: "χ", psi: "ψ", omega: "ω", Gamma: "Γ", Delta: "Δ", Theta: "Θ",
    Lambda: "Λ", Xi: "Ξ", Pi: "Π", Sigma: "Σ", Phi: "Φ", Psi: "Ψ", Omega: "Ω"};
  const SYMBOLS = {times: "×", cdot: "·", le: "≤", leq: "≤", ge: "≥", geq: "≥", ne: "≠",
    neq: "≠", approx: "≈", sim: "∼", in: "∈", pm: "±", mp: "∓", infty: "∞", partial: "∂",
    nabla: "∇", ell: "ℓ", circ: "∘", dots: "…", ldots: "…", cdots: "⋯", to: "→",
    rightarrow: "→", leftarrow: "←", Rightarrow: "⇒", uparrow: "↑", downarrow: "↓",
    sum: "∑", prod: "∏", int: "∫", lvert: "|", rvert: "|", vert: "|", "|": "‖", lVert: "‖",
    rVert: "‖", langle: "⟨", rangle: "⟩", quad: " ", qquad: " ", ",": " ", ";": " ", ":": " ",
    " ": " ", "!": "", left: "", right: "", big: "", Big: "", displaystyle: "",
    "{": "{", "}": "}", "%": "%", "&": "&", "_": "_", "#": "#", "$": "$"};
  const ACCENTS = {dot: "\u0307", ddot: "\u0308", bar: "\u0304", hat: "\u0302", tilde: "\u0303",
    vec: "\u20d7", overline: "\u0305"};
  const FONTS = new Set(["mathbf", "mathrm", "mathit", "mathsf", "mathtt", "mathcal",
    "boldsymbol", "bm", "text", "textrm", "textit", "textbf", "operatorname", "mbox"]);
  const SUB = {"0": "₀", "1": "₁", "2": "₂", "3": "₃", "4": "₄", "5": "₅", "6": "₆", "7": "₇",
    "8": "₈", "9": "₉", "+": "₊", "-": "₋", "−": "₋", "=": "₌", "(": "₍", ")": "₎", a: "ₐ",
    e: "ₑ", h: "ₕ", i: "ᵢ", j: "ⱼ", k: "ₖ", l: "ₗ", m: "ₘ", n: "ₙ", o: "ₒ", p: "ₚ", r: "ᵣ",
    s: "ₛ", t: "ₜ", u: "ᵤ", v: "ᵥ", x: "ₓ", "β": "ᵦ", "γ": "ᵧ", "ρ": "ᵨ", "φ": "ᵩ", "χ": "ᵪ"};
  const SUP = {"0": "⁰", "1": "¹", "2": "²", "3": "³", "4": "⁴", "5": "⁵", "6": "⁶", "7": "⁷",
    "8": "⁸", "9": "⁹", "+": "⁺", "-": "⁻", "−": "⁻", "=": "⁼", "(": "⁽", ")": "⁾", n: "ⁿ",
    i: "ⁱ", T: "ᵀ", "∘": "°", "′": "′", "*": "*"};

  const has = (map, key) => Object.prototype.hasOwnProperty.call(map, key);

  /** TeX as plain text for a search result: `\dot q_0 \le 0` -> "q̇₀ ≤ 0",
   * `h = 2\times10^{-5}` -> "h = 2×10⁻⁵", `V_{Ez}` -> "V_Ez" (no subscript letters for
   * those); never a backslash, a brace or a dollar left. */
  function texToText(tex) {
    let i = 0;
    const src = tex;
    function group() {   // the next argument: {...} or one token
      while (src[i] === " ") i++;
      if (src[i] === "{") {
        let depth = 0, j = i;
        for (; j < src.length; j++) {
          if (src[j] === "{") depth++;
          else if (src[j] === "}" && --depth === 0) break;
        }
        const inner = src.slice(i + 1, j);
        i = j + 1;
        return texToText(inner);
      }
      if (src[i] === "\\") return token();
      return src[i++] || "";
    }
    function script(map, mark) {
      const body = group().trim();
      const chars = Array.from(body);
      if (chars.length && chars.every(c => has(map, c))) return chars.map(c => map[c]).join("");
      return mark + body;
    }
    function token() {   // at a backslash
      i++;
      const m = /^[A-Za-z]+/.exec(src.slice(i));
      const name = m ? m[0] : src[i];
      i += name ? name.length : 0;
      if (name === "(" || name === ")" || name === "[" || name === "]") return " ";
      if (name === "\\") return "; ";
      if (name === "begin" || name === "end") { group(); return " "; }
      if (has(GREEK, name)) return GREEK[name];
      if (has(SYMBOLS, name)) return SYMBOLS[name];
      if (has(ACCENTS, name)) {
        const body = group();
        return body.length === 1 ? body + ACCENTS[name] : body;
      }
      if (FONTS.has(name)) return group();
      if (name === "frac" || name === "tfrac" || name === "dfrac") {
        const a = group(), b = group();
        const wrap = x => (/^[\w.\u0370-\u03ff]+$/.test(x) ? x : `(${x})`);
        return `${wrap(a)}/${wrap(b)}`;
      }
      if (name === "sqrt") return "√" + group();
      return name;   // \cos, \max, \exp ... and anything else: its name
    }
    let out = "";
    while (i < src.length) {
      const c = src[i];
      if (c === "\\") out += token();
      else if (c === "_") { i++; out += script(SUB, "_"); }
      else if (c === "^") { i++; out += script(SUP, "^"); }
      else if (c === "{" ) out += group();
      else if (c === "}" || c === "$") i++;
      else if (c === "&") { out += " "; i++; }
      else { out += c; i++; }
    }
    return out.replace(/\s+/g, " ");
  }

  /** Sphinx's search results summarise each page from its HTML source, where mathematics is
   * still TeX (MathJax typesets it in the page, not in the summary) and folded code cells are
   * text like any other: "... stops it with EventLocator on \(V_{Ez}\) ...".  The summary is
   * made here from the page with its mathematics written as plain text (texToText) and
   * without the code of its cells. */
  function readableSearchSummaries() {
    // searchtools.js declares `const Search` at its top level: a global binding, not a
    // property of window
    // eslint-disable-next-line no-undef
    const S = typeof Search !== "undefined" ? Search : window.Search;
    if (!S || typeof S.htmlToText !== "function" || S.htmlToText.granlib) return;
    const original = S.htmlToText;
    const plain = function (htmlString, anchor) {
      try {
        const doc = new DOMParser().parseFromString(htmlString, "text/html");
        doc.querySelectorAll(".cell_input, .cell details.above-input, .cell details.below-input")
          .forEach(e => e.remove());
        doc.querySelectorAll(".math").forEach(e => {
          e.textContent = " " + texToText(e.textContent).trim() + " ";
        });
        return original.call(this, doc.documentElement.outerHTML, anchor);
      } catch (err) {
        return original.call(this, htmlString, anchor);
      }
    };
    plain.granlib = true;
    S.htmlToText = plain;
  }

  // the figures drawn wider than this (px) and at least this much wider than tall are the
  // book's multi-panel figures
  var WIDE_FIGURE = 800, WIDE_RATIO = 1.6;

  function markWide(img) {
    var w = img.naturalWidth, h = img.naturalHeight;
    if (!w || !h || w < WIDE_FIGURE || w / h < WIDE_RATIO) return;
    if (img.closest(".granlib-wide-figure")) return;
    var box = document.createElement("div");
    box.className = "granlib-wide-figure";
    box.style.setProperty("--granlib-figure-width", Math.round(0.9 * w) + "px");
    img.parentNode.insertBefore(box, img);
    var link = document.createElement("a");
    link.href = img.src;
    link.title = "Open the figure at full size";
    link.appendChild(img);
    box.appendChild(link);
  }

  function wideFiguresScroll() {
    var imgs = document.querySelectorAll("article figure img, article .cell_output img");
    imgs.forEach(function (img) {
      if (img.complete) markWide(img);
      else img.addEventListener("load", function () { markWide(img); }, { once: true });
    });
  }

  function start() {
    setUp();
    keepNumbersWhole();
    readableSearchSummaries();
    wideFiguresScroll();
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
