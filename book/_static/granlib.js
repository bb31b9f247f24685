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

  function start() {
    setUp();
    keepNumbersWhole();
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
