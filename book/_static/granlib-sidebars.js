/* granlib's book: the sidebar toggles that a reader sees do what they say.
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
 */
(function () {
  "use strict";

  const KINDS = [
    {toggle: ".primary-toggle", sidebar: "pst-primary-sidebar", dialog: "pst-primary-sidebar-modal"},
    {toggle: ".secondary-toggle", sidebar: "pst-secondary-sidebar",
     dialog: "pst-secondary-sidebar-modal"},
  ];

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

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", setUp);
  else setUp();
})();
